# Crossed edge-to-edge contact at 45 degrees (edge_to_edge_crossed_45.yaml) on hex20 elements:
# 2 x 2 x 2 below (master), 3 x 3 x 3 above (slave), moved down by 0.15 as
# edge_to_edge_crossed_hex20.yaml. `python3 check.py --hex20 MORTISE OUT` runs both hex20 inputs
# (measured here: one active node from step 12 on, force = reactions, no penetration, Newton
# order 1.69).
#
title: "Crossed edge-to-edge contact, edges at 45 degrees, hex20"
mesh:
  - name: lower
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [2, 2, 2], element: hex20}
    transforms:
      - {rotate: {axis: [0, 1, 0], angle: 45}}
  - name: upper
    box: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5], divisions: [3, 3, 3], element: hex20}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}
      - {rotate: {axis: [0, 0, 1], angle: 45}}  # the edges cross at 45 degrees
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
  - {set: upper.zmax, components: [z], value: -0.15}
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
