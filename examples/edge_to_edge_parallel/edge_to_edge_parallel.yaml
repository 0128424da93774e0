# Parallel edge-to-edge contact (Farah 2018, seed 4.9.1.4): two unit cubes, each rotated 45
# degrees about its own x-axis, so that the lower cube's top edge and the upper cube's bottom edge
# are parallel (both along x, one above the other), d = 0.083 apart. Non-matching meshes along
# the edges: 3 elements on the lower (master) edge, 4 on the upper (slave) one. The lower cube is
# held at its two lower faces; the upper cube's two upper faces are moved down by d_max = 0.166
# in 50 steps (contact from t = 0.5). Neo-Hooke, E = 2.25e6, nu = 0 (as seed 4.9.1.3). With
# nu = 0 the state along the edges is uniform, so the line load along the contact line is
# constant: an edge-to-edge patch test.
#
# Formulation point_line_surface: the slave edge is a feature line (line multipliers, vertices at
# its ends), the master's ridge a master feature edge; each slave edge segment is integrated along
# the ridge (1D closest points, the gap along the master's averaged normal on the ridge).
title: "Parallel edge-to-edge contact"
mesh:
  - name: lower
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [3, 3, 3], element: hex8}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}  # top edge: the images of y = 0.5 and z = 0.5
  - name: upper
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [4, 4, 4], element: hex8}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}  # bottom edge: the images of y = -0.5, z = -0.5
      - {translate: [0, 0, 1.4972135623730951]}  # sqrt(2) + 0.083
materials:
  cube: {model: neo_hooke, E: 2.25e6, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: cube}
  upper: {blocks: [upper.box], material: cube}
boundary_conditions:
  # Lower cube: its two lower faces (the images of y = -0.5 and z = -0.5) fixed.
  - {set: lower.ymin, components: [x, y, z], value: 0}
  - {set: lower.zmin, components: [x, y, z], value: 0}
  # Upper cube: its two upper faces (the images of y = 0.5 and z = 0.5) moved down by 0.166.
  - {set: upper.ymax, components: [x, y], value: 0}
  - {set: upper.zmax, components: [x, y], value: 0}
  - {set: upper.ymax, components: [z], value: -0.166}
  - {set: upper.zmax, components: [z], value: -0.166}
interfaces:
  - {name: edges, type: contact, slave: [upper.ymin, upper.zmin], master: [lower.ymax, lower.zmax],
     formulation: point_line_surface}
steps: {end_time: 1.0, n_steps: 50}
solver:
  # residual_abs well below the 1e-5 of the other contact examples, so that every step shows
  # its last Newton iterations (round-off is about 3e-10 here).
  newton: {residual_rel: 1.0e-10, residual_abs: 1.0e-9}
checks:
  # Loads (none) and reactions balance: the contact force reaches the supports.
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}
  - {name: no_penetration, quantity: penetration, interface: edges, expect: 0, abs_tol: 1.0e-8}
  # Parallel edges: the same line load at every active edge node (seed 4.9.1.4).
  - {name: constant_line_load, quantity: line_traction, component: normal, interface: edges,
     reduction: spread, expect: 0, abs_tol: 1.0e-10}
