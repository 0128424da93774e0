# The mortar contact patch test (Farah 2018, §4.9.1.2; docs/theory.md §8). A 5 x 5 x 4 block
# (slave, its bottom face) rests on a 10 x 10 x 4 block (master, its top face), non-matching
# meshes; pressure p = 1 on the top of the upper block and on the part of the lower block's top
# it does not cover. Compressible neo-Hooke, E = 1000, nu = 0: the exact solution is a uniform
# uniaxial state, sigma_zz = -1 in both blocks, contact traction 1 at every slave node, total
# contact force 25.
#
# This variant uses formulation point_line_surface (seed 4.9.1.2 proper): the four corners of
# the slave face carry point multipliers, its rim line multipliers, the inner nodes surface
# multipliers whose shape functions are modified next to the rim. The surface multipliers carry
# the whole pressure; line and point multipliers stay ~0 with zero gap (the limit case), and the
# post-processed traction is 1 at every slave node, rim and corners included.
# Saddle-point variant of contact_patch_hex8_pls.yaml (which is condensed, the default for dual
# multipliers): the multipliers are unknowns; the same results (scripts/compare_contact_runs.py).
title: "Contact patch test (hex8), point, line and surface multipliers, saddle point"
mesh:
  - name: lower
    box: {min: [0, 0, 0], max: [10, 10, 4], divisions: [20, 20, 8], element: hex8}
  - name: upper
    box: {min: [2.5, 2.5, 4], max: [7.5, 7.5, 8], divisions: [7, 7, 5], element: hex8}
sets:
  - {name: lower.free_top, from: lower.zmax, outside: {min: [2.5, 2.5, 3], max: [7.5, 7.5, 5]}}
materials:
  rubber: {model: neo_hooke, E: 1000, nu: 0.0}
bodies:
  lower: {blocks: [lower.box], material: rubber}
  upper: {blocks: [upper.box], material: rubber}
boundary_conditions:
  - {set: lower.zmin, components: [x, y, z], value: 0}
  # nu = 0: the exact solution has no lateral displacement; holding the loaded top face
  # laterally removes the upper block's rigid sliding and twisting without disturbing it.
  - {set: upper.zmax, components: [x, y], value: 0}
loads:
  - {type: pressure, side_set: upper.zmax, value: 1.0}
  - {type: pressure, side_set: lower.free_top, value: 1.0}
interfaces:
  - {name: contact, type: contact, slave: upper.zmin, master: lower.zmax, formulation: point_line_surface,
     solution: saddle_point}
steps: {end_time: 1.0, n_steps: 2}
solver:
  newton: {residual_rel: 1.0e-12, residual_abs: 1.0e-11}
checks:
  - {name: sigma_zz_upper, quantity: stress, component: zz, body: upper, at: quadrature_points,
     expect: -1.0, rel_tol: 1.0e-10}
  - {name: sigma_zz_lower, quantity: stress, component: zz, body: lower, at: quadrature_points,
     expect: -1.0, rel_tol: 1.0e-10}
  - {name: sigma_xx_upper, quantity: stress, component: xx, body: upper, reduction: max_abs,
     expect: 0, abs_tol: 1.0e-10}
  - {name: sigma_xz_lower, quantity: stress, component: xz, body: lower, reduction: max_abs,
     expect: 0, abs_tol: 1.0e-10}
  - {name: top_uz, quantity: displacement, component: z, set: upper.zmax,
     expect: -0.007996000001, rel_tol: 1.0e-9}
  - {name: interface_uz, quantity: displacement, component: z, set: upper.zmin,
     expect: -0.0039980000005, rel_tol: 1.0e-9}
  - {name: traction, quantity: contact_traction, component: normal, interface: contact,
     expect: 1.0, rel_tol: 1.0e-10}
  - {name: traction_tangential, quantity: contact_traction, component: x, interface: contact,
     reduction: max_abs, expect: 0, abs_tol: 1.0e-10}
  - {name: slave_force, quantity: slave_contact_force, component: z, interface: contact,
     expect: 25.0, rel_tol: 1.0e-10}
  - {name: master_force, quantity: master_contact_force, component: z, interface: contact,
     expect: -25.0, rel_tol: 1.0e-10}
  - {name: no_penetration, quantity: normal_gap, interface: contact, reduction: max_abs,
     expect: 0, abs_tol: 1.0e-10}
