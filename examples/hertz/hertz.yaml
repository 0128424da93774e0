# Hertz contact: an elastic sphere (R = 8, E = 200, nu = 0.3) pressed with F = 10 onto a block
# 10^4 times stiffer (practically rigid). A quarter of the lower half-sphere is modelled: symmetry
# planes x = 0 and y = 0, the load as a uniform traction on the cut z = R (a quarter of F). The
# sphere is held vertically only by contact (its active set starts from the gap: the tip node).
# Hertz (1882) with 1/E* = (1 - nu^2)/E + (1 - nu_b^2)/E_b: contact radius
# a = (3 F R / (4 E*))^(1/3) = 0.648737, peak pressure p0 = 3 F / (2 pi a^2) = 11.345,
# p(r) = p0 sqrt(1 - r^2 / a^2). a / R = 0.08.
title: "Hertz contact of a sphere on a stiff block (tet10 on hex8)"
mesh:
  - name: ball
    file: ball.geo
    order: 2
    size_factor: 1.0
  - name: block
    box: {min: [0, 0, -2], max: [3, 3, 0], divisions: [6, 6, 4], element: hex8}
sets:
  # Only the part of the sphere that can touch the block is a contact surface.
  - {name: ball.near_tip, from: ball.surface, inside: {min: [-1, -1, -1], max: [1.6, 1.6, 0.5]}}
materials:
  ball: {model: neo_hooke, E: 200, nu: 0.3}
  block: {model: neo_hooke, E: 2.0e6, nu: 0.3}
bodies:
  ball: {blocks: [ball.ball], material: ball}
  block: {blocks: [block.box], material: block}
boundary_conditions:
  - {set: ball.sym_x, components: [x], value: 0}
  - {set: ball.sym_y, components: [y], value: 0}
  - {set: block.xmin, components: [x], value: 0}
  - {set: block.ymin, components: [y], value: 0}
  - {set: block.zmin, components: [x, y, z], value: 0}
loads:
  # F / (pi R^2) over the quarter disc z = R: a quarter of F = 10.
  - {type: traction, side_set: ball.top, vector: [0, 0, -0.0497359197162173]}
interfaces:
  # Starting with the tip node alone in contact, the first Newton iteration would see a sphere
  # balanced on one node; starting with the nodes within 0.06 of the block (r < 1, wider than the
  # final contact radius) lets the semi-smooth Newton method release the ones that pull.
  - {name: contact, type: contact, slave: ball.near_tip, master: block.zmax,
     initial_active_gap: 0.06}
steps: {end_time: 1.0, n_steps: 4}
solver:
  newton: {residual_rel: 1.0e-9, residual_abs: 1.0e-8}
output: {vtu: true}
checks:
  # The load is a quarter of F up to the area of the meshed disc (its rim is a quadratic arc).
  - {name: contact_force, quantity: slave_contact_force, component: z, interface: contact,
     expect: 2.5, rel_tol: 1.0e-4}
  - {name: master_force, quantity: master_contact_force, component: z, interface: contact,
     expect: -2.5, rel_tol: 1.0e-4}
  - {name: peak_pressure, quantity: contact_traction, component: normal, interface: contact,
     reduction: max, expect: 11.344987023810848, rel_tol: 0.05}
  # The mortar constraint: no weighted penetration (weighted gap / D at the covered nodes).
  - {name: no_penetration, quantity: mortar_gap, interface: contact, reduction: min,
     expect: 0, abs_tol: 1.0e-9}
  # The nodes themselves: a faceted sphere on a plane penetrates between weighted-gap zeros by
  # a fraction of the sagitta h^2 / (8 R) (about 3e-8 here).
  - {name: nodal_penetration, quantity: penetration, interface: contact, expect: 0,
     abs_tol: 1.0e-6}
