# Edge-to-surface contact (Farah 2018, seed 4.9.1.3): an elastic cube, edge l = 2, rotated 45
# degrees about x (one edge becomes the lowest feature) and 45 degrees about z (that edge lies
# along the plate's diagonal), d = 0.0229 above a rigid plate (every node of its top and bottom faces
# fixed; the seed's rigid plate). Its two upper faces are moved down by d_max = 0.2 in 12
# steps. Neo-Hooke, E = 2.25e6, nu = 0. With nu = 0 the state along the edge is uniform (the
# free end faces do not disturb it), so the line load along the contact edge is constant.
#
# Formulation point_line_surface: the cube's lowest edge and the rims of the slave faces are
# feature edges (line multipliers), their corners vertices (point multipliers), the rest
# surface nodes. The same problem with formulation mortar and node_to_segment:
# edge_contact_mortar.yaml, edge_contact_nts.yaml (README.md compares them).
title: "Edge-to-surface contact, classical mortar (surface multipliers)"
mesh:
  - name: cube
    box: {min: [-1, -1, -1], max: [1, 1, 1], divisions: [4, 4, 4], element: hex8}
    transforms:
      - {rotate: {axis: [1, 0, 0], angle: 45}}
      - {rotate: {axis: [0, 0, 1], angle: 45}}
      - {translate: [0, 0, 1.4371135623730951]}  # sqrt(2) + 0.0229
  - name: plate
    box: {min: [-0.75, -0.75, -0.5], max: [0.75, 0.75, 0], divisions: [6, 6, 2], element: hex8}
materials:
  cube: {model: neo_hooke, E: 2.25e6, nu: 0.0}
  plate: {model: neo_hooke, E: 2.25e6, nu: 0.0}
bodies:
  cube: {blocks: [cube.box], material: cube}
  plate: {blocks: [plate.box], material: plate}
boundary_conditions:
  - {set: plate.zmin, components: [x, y, z], value: 0}
  - {set: plate.zmax, components: [x, y, z], value: 0}  # rigid: the master surface is fixed
  # The cube's two upper faces (the images of y = 1 and z = 1) move down by 0.2 (ramped).
  - {set: cube.ymax, components: [x, y], value: 0}
  - {set: cube.zmax, components: [x, y], value: 0}
  - {set: cube.ymax, components: [z], value: -0.2}
  - {set: cube.zmax, components: [z], value: -0.2}
interfaces:
  - {name: edge, type: contact, slave: [cube.ymin, cube.zmin], master: plate.zmax,
     formulation: mortar}
steps: {end_time: 1.0, n_steps: 12}
solver:
  newton: {residual_rel: 1.0e-10, residual_abs: 1.0e-5}
checks:
  # Loads (none) and reactions balance: the contact force reaches the supports.
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}
  - {name: no_penetration, quantity: penetration, interface: edge, expect: 0, abs_tol: 1.0e-8}
