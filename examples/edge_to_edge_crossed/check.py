#!/usr/bin/env python3
"""Crossed edge-to-edge contact (seed fig. 4.23): runs edge_to_edge_crossed.yaml (edges at 90
degrees) and edge_to_edge_crossed_45.yaml (45 degrees) and checks, at every step:

  * the normal contact force equals the reaction: slave contact force z = -(reaction z of the
    upper cube's moved face) = reaction z of the lower cube's fixed face, to 1e-8 relative;
  * slave and master contact forces balance (1e-10 relative);
  * no slave node penetrates the other cube (max_penetration <= 1e-8 x element size);
  * contact reduces to a point: one active slave node once the edges touch;
  * Newton converges quadratically: the order from the last three residuals above round-off is
    above 1.6 (the only step with three is the first with contact, whose first iterate is not
    yet asymptotic: 1.80 at 90 degrees, 2.21 at 45; later steps reach round-off in two).

  python3 check.py MORTISE OUT
  python3 check.py --hex20 MORTISE OUT   (edge_to_edge_crossed_hex20.yaml and
                                          edge_to_edge_crossed_45_hex20.yaml instead: quadratic
                                          segments on both edges, d_max 0.15)
"""
import csv
import json
import math
import os
import subprocess
import sys

H = 0.25  # slave element size


def order(step):
    r = [it["residual_norm"] for it in step["iterations"][1:]]
    r = [x for x in r if r and x > 1e-11 * max(r)]
    if len(r) < 3:
        return float("nan")
    return math.log(r[-1] / r[-2]) / math.log(r[-2] / r[-3])


def check(name, out, failures):
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "globals.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["step"] != "0"]  # row 0: t = 0
    if summary["status"] != "ok":
        failures.append(f"{name}: status {summary['status']}")
    first = None
    orders = []
    for step, row in zip(summary["steps"], rows):
        c = [i for i in step["interfaces"] if i["name"] == "edges"][0]
        fz = c["slave_contact_force"][2]
        up = float(row["reaction_upper.zmax_z"])
        low = float(row["reaction_lower.zmin_z"])
        scale = max(abs(fz), 1.0)
        if abs(fz + up) > 1e-8 * scale or abs(fz - low) > 1e-8 * scale:
            failures.append(f"{name} step {step['step']}: contact force {fz} vs reactions "
                            f"{-up} (upper), {low} (lower)")
        if abs(fz + c["master_contact_force"][2]) > 1e-10 * scale:
            failures.append(f"{name} step {step['step']}: slave and master forces differ")
        if c["max_penetration"] > 1e-8 * H:
            failures.append(f"{name} step {step['step']}: penetration {c['max_penetration']}")
        if c["active_nodes"] > 0:
            first = first or step["step"]
            if c["active_nodes"] != 1:
                failures.append(f"{name} step {step['step']}: {c['active_nodes']} active nodes")
        o = order(step)
        if not math.isnan(o):
            orders.append(o)
    last = [i for i in summary["steps"][-1]["interfaces"] if i["name"] == "edges"][0]
    best = max(orders) if orders else float("nan")
    print(f"{name}: first contact step {first}, final contact force "
          f"{last['slave_contact_force'][2]:.6g}, Newton order {best:.2f}")
    if first is None:
        failures.append(f"{name}: no contact")
    if not best > 1.6:
        failures.append(f"{name}: Newton order {best:.2f}")


def main(argv):
    hex20 = "--hex20" in argv
    argv = [a for a in argv if a != "--hex20"]
    if len(argv) != 3:
        sys.exit(__doc__)
    mortise, out = argv[1], argv[2]
    here = os.path.dirname(os.path.abspath(__file__))
    failures = []
    names = (["edge_to_edge_crossed_hex20", "edge_to_edge_crossed_45_hex20"] if hex20 else
             ["edge_to_edge_crossed", "edge_to_edge_crossed_45"])
    for name in names:
        target = os.path.join(out, name)
        subprocess.run([mortise, "run", os.path.join(here, name + ".yaml"), "-o", target],
                       check=True, stdout=subprocess.DEVNULL)
        check(name, target, failures)
    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("crossed edges: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
