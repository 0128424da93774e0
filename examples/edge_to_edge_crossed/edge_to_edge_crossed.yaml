# Crossed edge-to-edge contact (Farah 2018, seed fig. 4.23): the lower unit cube rotated 45 degrees
# about y (its top edge along y), the upper one 45 degrees about x (its bottom edge along x), so
# that the edges cross at 90 degrees, d = 0.083 apart; the lower cube is held at one of its
# lower faces, one of the upper cube's upper faces is moved down by 0.166 in 20 steps (one face
# each, so that the reaction sums count every node once). Neo-Hooke,
# E = 2.25e6, nu = 0. Contact reduces to a point: the slave edge node nearest to the crossing
# carries the crossing's constraint (line-to-line, along the common normal of the two edges).
title: "Crossed edge-to-edge contact"
mesh:
  - name: lower
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [3, 3, 3], element: hex8}
    transforms:
      - {rotate: {axis: [0, 1, 0], angle: 45}}
  - name: upper
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [4, 4, 4], element: hex8}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}
      - {translate: [0, 0, 1.4972135623730951]}  # sqrt(2) + 0.083
materials:
  cube: {model: neo_hooke, E: 2.25e6, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: cube}
  upper: {blocks: [upper.box], material: cube}
boundary_conditions:
  # Lower cube: one lower face (the image of z = -0.5) fixed.
  - {set: lower.zmin, components: [x, y, z], value: 0}
  # Upper cube: one upper face (the image of z = 0.5) moved down by 0.166.
  - {set: upper.zmax, components: [x, y], value: 0}
  - {set: upper.zmax, components: [z], value: -0.166}
interfaces:
  - {name: edges, type: contact, slave: [upper.ymin, upper.zmin], master: [lower.xmin, lower.zmax],
     formulation: point_line_surface}
steps: {end_time: 1.0, n_steps: 20}
solver:
  newton: {residual_rel: 1.0e-10, residual_abs: 1.0e-5}
checks:
  # Loads (none) and reactions balance: the contact force reaches the supports.
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}
  - {name: no_penetration, quantity: penetration, interface: edges, expect: 0, abs_tol: 1.0e-8}
  # Crossed edges touch in one point: one slave node carries the force.
  - {name: point_contact, quantity: active_nodes, interface: edges, expect: 1, abs_tol: 0}
