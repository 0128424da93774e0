#!/usr/bin/env python3
"""Edge-to-surface contact (seed 4.9.1.3): the three formulations side by side.

Reads <dir>/summary.json of the runs of edge_contact.yaml (point_line_surface),
edge_contact_mortar.yaml (dual multipliers), edge_contact_nts.yaml, and optionally
edge_contact_hex20.yaml and edge_contact_mortar_standard.yaml (classical mortar with standard
multipliers), and prints, per formulation, the first step
with contact, the largest penetration of a slave node into the plate over all steps, the
traction range at the end (line load along the edge for point_line_surface, surface traction
for the others), the total contact force and the Newton iterations per step.

  python3 compare.py RESULTS_PLS RESULTS_MORTAR RESULTS_NTS [RESULTS_HEX20 [RESULTS_STD]] [--check]
  python3 compare.py --run MORTISE OUT [--check]   (runs all five inputs into OUT/<name>)

--check asserts what the seed reports and README.md states:
- point_line_surface (hex8 and hex20) does not penetrate (node penetration <= 1e-8 x element
  size) and gives a constant line load along the edge (relative spread below 1e-8);
- classical mortar with standard multipliers behaves as the seed's classical mortar: contact
  is detected later than with point_line_surface, the edge penetrates by more than a tenth of
  the element size, and the contact force is below three quarters of point_line_surface's;
- classical mortar with dual multipliers detects contact no later than point_line_surface and
  does not penetrate (it holds the edge above the plate instead);
- node_to_segment gives point_line_surface's force, the same at every active node;
- every run balances its contact force (slave = -master) and shows quadratic convergence
  (order > 1.8 in the steps whose residuals stay above round-off).
"""
import json
import math
import sys

H = 0.5  # cube element size (2 / 4)


def load(path):
    with open(path + "/summary.json") as f:
        return json.load(f)


def contact(step):
    return [i for i in step["interfaces"] if i["name"] == "edge"][0]


def rate(step):
    """Order of the last three residuals above the round-off floor (1e-11 x the step's largest)."""
    r = [it["residual_norm"] for it in step["iterations"][1:]]
    if not r:
        return float("nan")
    r = [x for x in r if x > 1e-11 * max(r)]
    if len(r) < 3:
        return float("nan")
    return math.log(r[-1] / r[-2]) / math.log(r[-2] / r[-3])


def best_rate(steps):
    rates = [rate(st) for st in steps]
    rates = [x for x in rates if not math.isnan(x)]
    return max(rates) if rates else float("nan")


def row(name, s):
    steps = s["steps"]
    first = next((st["step"] for st in steps if contact(st)["active_nodes"] > 0), None)
    pen = max(contact(st)["max_penetration"] for st in steps)
    c = contact(steps[-1])
    if c["line_traction_min"] is not None:
        t_min, t_max, kind = c["line_traction_min"], c["line_traction_max"], "line load"
    else:
        t_min, t_max, kind = c["traction_min"], c["traction_max"], "traction"
    iters = [len(st["iterations"]) - 1 for st in steps]
    return {"name": name, "first": first, "pen": pen, "t_min": t_min, "t_max": t_max,
            "kind": kind, "fz": c["slave_contact_force"][2], "mz": c["master_contact_force"][2],
            "iters": iters, "rate": best_rate(steps), "status": s.get("status")}


def main(argv):
    check = "--check" in argv
    paths = [a for a in argv[1:] if not a.startswith("--")]
    if "--run" in argv:
        import os
        import subprocess
        mortise, out = paths
        here = os.path.dirname(os.path.abspath(__file__))
        paths = []
        for name in ["edge_contact", "edge_contact_mortar", "edge_contact_nts",
                     "edge_contact_hex20", "edge_contact_mortar_standard"]:
            target = os.path.join(out, name)
            subprocess.run([mortise, "run", os.path.join(here, name + ".yaml"), "-o", target],
                           check=True, stdout=subprocess.DEVNULL)
            paths.append(target)
    if len(paths) not in (3, 4, 5):
        sys.exit(__doc__)
    names = ["point_line_surface", "mortar (dual)", "node_to_segment",
             "point_line_surface hex20", "mortar (standard)"]
    rows = [row(n, load(p)) for n, p in zip(names, paths)]
    print(f"{'formulation':26s} {'first':>5s} {'max node penetration':>21s} "
          f"{'traction min':>13s} {'max':>13s} {'':9s} {'F_z':>12s} rate  iterations")
    for r in rows:
        print(f"{r['name']:26s} {r['first']:5d} {r['pen']:21.3e} {r['t_min']:13.6g} "
              f"{r['t_max']:13.6g} {r['kind']:9s} {r['fz']:12.6g} {r['rate']:4.2f}  {r['iters']}")
    if not check:
        return 0
    failures = []
    pls, mortar, nts = rows[:3]
    combined = [pls] + rows[3:4]
    for r in rows:
        if r["status"] != "ok":
            failures.append(f"{r['name']}: status {r['status']}")
        if abs(r["fz"] + r["mz"]) > 1e-8 * abs(r["fz"]):
            failures.append(f"{r['name']}: slave force {r['fz']} != -master force {r['mz']}")
        if not r["rate"] > 1.8:
            failures.append(f"{r['name']}: observed Newton order {r['rate']:.2f} <= 1.8")
    for r in combined:
        if not r["pen"] <= 1e-8 * H:
            failures.append(f"{r['name']} penetrates by {r['pen']:.3e}")
        spread = (r["t_max"] - r["t_min"]) / r["t_max"]
        if not spread < 1e-8:
            failures.append(f"{r['name']} line load not constant: spread {spread:.2e}")
    if mortar["first"] is None or not mortar["first"] <= pls["first"]:
        failures.append(f"mortar (dual): first contact in step {mortar['first']}, "
                        f"after point_line_surface's {pls['first']}")
    if not mortar["pen"] <= 1e-8 * H:
        failures.append(f"mortar (dual) penetrates by {mortar['pen']:.3e}")
    if not abs(nts["fz"] - pls["fz"]) <= 1e-8 * abs(pls["fz"]):
        failures.append(f"node_to_segment force {nts['fz']} != point_line_surface's {pls['fz']}")
    if not (nts["t_max"] - nts["t_min"]) <= 1e-8 * nts["t_max"]:
        failures.append(f"node_to_segment nodal force per area not constant: "
                        f"{nts['t_min']} ... {nts['t_max']}")
    for r in rows[4:]:  # the seed's classical mortar: late, penetrating, too small a force
        if r["first"] is None or not r["first"] > pls["first"]:
            failures.append(f"{r['name']}: first contact in step {r['first']}, "
                            f"not after point_line_surface's {pls['first']}")
        if not r["pen"] > 0.1 * H:
            failures.append(f"{r['name']}: penetration {r['pen']:.3e} not above 0.1 h")
        if not abs(r["fz"]) < 0.75 * abs(pls["fz"]):
            failures.append(f"{r['name']}: force {r['fz']} not below 0.75 x {pls['fz']}")
    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("edge contact comparison: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
