# A first contact problem (docs/quickstart_contact.md): a soft punch pressed into a stiff block.
# The punch (1 x 1 x 0.5, rubber-like, E = 10) sits on the block (2 x 2 x 1, E = 1e5); its top
# is held laterally and moved down by 0.02 in two steps. Frictionless: the punch's bottom slides
# outwards as it is compressed (nu = 0.3), so the contact pressure is not uniform.
title: "A soft punch on a stiff block"
mesh:
  - name: block
    box: {min: [0, 0, 0], max: [2, 2, 1], divisions: [6, 6, 2], element: hex8}
  - name: punch
    box: {min: [0.5, 0.5, 1], max: [1.5, 1.5, 1.5], divisions: [4, 4, 2], element: hex8}
materials:
  stiff: {model: neo_hooke, E: 1.0e5, nu: 0.3}
  rubber: {model: neo_hooke, E: 10, nu: 0.3}
bodies:
  block: {blocks: [block.box], material: stiff}
  punch: {blocks: [punch.box], material: rubber}
boundary_conditions:
  - {set: block.zmin, components: [x, y, z], value: 0}
  - {set: punch.zmax, components: [x, y], value: 0}
  - {set: punch.zmax, components: [z], value: -0.02}
interfaces:
  # The softer, finer side is the slave; the formulation is the default (auto).
  - {name: contact, type: contact, slave: punch.zmin, master: block.zmax}
steps: {n_steps: 2}
checks:
  # What must hold whatever the mesh: the supports carry what the contact transmits, no node of
  # the punch sinks into the block, and the whole bottom of the punch is in contact.
  - {name: balance, quantity: equilibrium, expect: 0, abs_tol: 1.0e-10}
  - {name: no_penetration, quantity: penetration, interface: contact, expect: 0, abs_tol: 1.0e-5}
  - {name: all_in_contact, quantity: active_nodes, interface: contact, expect: 25, abs_tol: 0}
  - {name: pressed, quantity: contact_traction, component: normal, interface: contact,
     reduction: min, expect: 0.4, abs_tol: 0.4}
