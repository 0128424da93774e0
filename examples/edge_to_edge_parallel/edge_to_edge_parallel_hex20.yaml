# The parallel edge-to-edge example (edge_to_edge_parallel.yaml) on quadratic elements: hex20,
# 2 x 2 x 2 below (master) and 3 x 3 x 3 above (slave), so 3-node edge segments on both sides
# (the line-to-line coupling along the ridge, the point-to-edge coupling of the vertices and
# the ridge's normals on quadratic faces). The upper cube is moved down by 0.15 instead of 0.166:
# on this coarse mesh the lower cube's element at the ridge inverts under the line load near
# 0.158. Measured (check.py --spread 1e-9): the same line load at every active edge node (5 line
# nodes, corners and mid nodes; relative spread 2e-10 in the first contact step, set by the
# Newton tolerance, 1e-13 after), no penetration, force = reactions, Newton order 1.97.
title: "Parallel edge-to-edge contact, hex20"
mesh:
  - name: lower
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [2, 2, 2], element: hex20}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}  # top edge: the images of y = 0.5 and z = 0.5
  - name: upper
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [3, 3, 3], element: hex20}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}  # bottom edge: the images of y = -0.5, z = -0.5
      - {translate: [0, 0, 1.4972135623730951]}  # sqrt(2) + 0.083
materials:
  cube: {model: neo_hooke, E: 2.25e6, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: cube}
  upper: {blocks: [upper.box], material: cube}
boundary_conditions:
  - {set: lower.ymin, components: [x, y, z], value: 0}
  - {set: lower.zmin, components: [x, y, z], value: 0}
  - {set: upper.ymax, components: [x, y], value: 0}
  - {set: upper.zmax, components: [x, y], value: 0}
  - {set: upper.ymax, components: [z], value: -0.15}
  - {set: upper.zmax, components: [z], value: -0.15}
interfaces:
  - {name: edges, type: contact, slave: [upper.ymin, upper.zmin], master: [lower.ymax, lower.zmax],
     formulation: point_line_surface}
steps: {end_time: 1.0, n_steps: 50}
solver:
  newton: {residual_rel: 1.0e-10, residual_abs: 1.0e-9}
checks:
  # Loads (none) and reactions balance: the contact force reaches the supports.
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}
  - {name: no_penetration, quantity: penetration, interface: edges, expect: 0, abs_tol: 1.0e-8}
  # Parallel edges: the same line load at every active edge node (seed 4.9.1.4).
  - {name: constant_line_load, quantity: line_traction, component: normal, interface: edges,
     reduction: spread, expect: 0, abs_tol: 1.0e-9}
