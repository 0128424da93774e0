# Ironing: a half-cylinder (R = 2, hex8, plane strain) starts 0.02 above an elastic block, is
# pressed 0.12 into it over 10 steps and then slid 4 along it over 40 steps, frictionless. The
# contact zone moves across the (coarser) master mesh: master faces enter and leave the contact
# every step or two; no step may fail and the normal force must stay smooth (see README.md).
title: "Ironing: a roller pressed into a block and slid along it (hex8, frictionless)"
mesh:
  - name: roller
    file: roller.geo
  - name: block
    box: {min: [-4, 0, -2], max: [8, 0.4, 0], divisions: [120, 1, 10], element: hex8}
materials:
  roller: {model: neo_hooke, E: 1000, nu: 0.3}
  block: {model: neo_hooke, E: 1000, nu: 0.3}
bodies:
  roller: {blocks: [roller.roller], material: roller}
  block: {blocks: [block.box], material: block}
boundary_conditions:
  # Plane strain: no displacement across the slab.
  - {set: roller.ymin, components: [y], value: 0}
  - {set: roller.ymax, components: [y], value: 0}
  - {set: block.ymin, components: [y], value: 0}
  - {set: block.ymax, components: [y], value: 0}
  - {set: block.zmin, components: [x, y, z], value: 0}
  # The roller's flat top: down by 0.14 (0.02 to close the gap) until t = 1, then along x by 4.
  - {set: roller.top, components: [z], value: {table: [[0, 0], [1, -0.14], [5, -0.14]]}}
  - {set: roller.top, components: [x], value: {table: [[0, 0], [1, 0], [5, 4.0]]}}
interfaces:
  # The block is the slave: its contact zone (the active set) moves with the roller.
  - {name: contact, type: contact, slave: block.zmax, master: roller.curved}
steps:
  times: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0,
          1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8,
          2.9, 3.0, 3.1, 3.2, 3.3, 3.4, 3.5, 3.6, 3.7, 3.8, 3.9, 4.0, 4.1, 4.2, 4.3, 4.4, 4.5, 4.6,
          4.7, 4.8, 4.9, 5.0]
solver:
  newton: {residual_rel: 1.0e-9, residual_abs: 1.0e-9}
checks:
  # The mortar constraint (weighted gap / D at the covered nodes) and the slave nodes themselves
  # (their distance to the roller's faces: between them the coarser roller's nodes press into
  # the block's faces, so the nodes lie up to about 1.6e-4 below the roller).
  - {name: no_penetration, quantity: mortar_gap, interface: contact, reduction: min,
     expect: 0, abs_tol: 1.0e-8}
  - {name: no_nodal_penetration, quantity: penetration, interface: contact, expect: 0,
     abs_tol: 1.0e-8}
  - {name: in_contact, quantity: active_nodes, interface: contact, expect: 20, abs_tol: 10}
  # Frictionless on a flat slave: the tangential force is round-off next to |F_z| ~ 19.
  - {name: no_friction, quantity: slave_contact_force, component: x, interface: contact,
     expect: 0, abs_tol: 2.0e-3}
