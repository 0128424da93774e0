#!/usr/bin/env python3
"""Parallel edge-to-edge contact (seed 4.9.1.4): runs edge_to_edge_parallel.yaml and checks, at
every step:

  * no slave node penetrates the lower cube (max_penetration <= 1e-8 x element size);
  * contact is along the edge only: every active slave node is a line or point node, and once
    the edges touch the inner line nodes of the slave edge (at least three) are active;
  * the line traction (line load) is the same at all active edge nodes: (max - min) <= 1e-10
    max (nu = 0: the exact line load is constant along the edge; measured: about 1e-14);
  * the normal contact force equals the reactions: slave contact force z = -(reaction z summed
    over the upper cube's nodes) = reaction z summed over the lower cube's nodes, to 1e-8
    relative (the reactions from results_*.vtu, every node once: the two faces held or moved on
    each cube share their edge nodes, so the per-set sums of globals.csv count those twice);
    the tangential components vanish (1e-8 of the normal force);
  * slave and master contact forces balance (1e-10 relative);
  * Newton converges quadratically: the order from the last three residuals above round-off of
    the first contact step is above 1.6 (measured 1.77 condensed; the later steps reach round-off in
    three iterations, 2 -> 1e-6 -> 3e-10, too few for an order, and report r_k+1 / r_k^2 as the
    constant of quadratic convergence); no cutback.

  python3 check.py MORTISE OUT [INPUT]
  python3 check.py --face-choices MORTISE OUT [INPUT]
  python3 check.py --spread 1e-9 MORTISE OUT edge_to_edge_parallel_hex20.yaml

INPUT: the input file (default: edge_to_edge_parallel.yaml next to this script;
edge_to_edge_parallel_opposite.yaml is the variant with one face on each side, on opposite
sides of the edges). --face-choices runs INPUT with every choice of the faces beside the edges
as slave and master sides (one or both of each cube's two faces there: 9 runs into OUT/<choice>)
and checks each as above, and that all give the same normal force to 1e-10. --spread TOL
replaces the line load's allowed relative spread (1e-10): the hex20 variant's first contact
step ends at the Newton tolerance with a spread of 2e-10 (1e-13 in the later steps).
"""
import base64
import json
import math
import os
import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

H = 0.25  # slave element size
SPREAD = 1e-10  # allowed relative spread of the line load (--spread)
ROUND_OFF = 1e-8  # residual norms below this are round-off (the floor is about 3e-10)


def read_vtu(path):
    """Point and cell arrays of a Mortise .vtu (base64 'binary' or ascii, UInt64 header)."""
    root = ET.parse(path).getroot()
    arrays = {}
    for da in root.iter("DataArray"):
        n_comp = int(da.get("NumberOfComponents", "1"))
        kind = {"Float64": "d", "Int32": "i", "Int64": "q", "UInt8": "B"}[da.get("type")]
        text = (da.text or "").strip()
        if da.get("format") == "ascii":
            values = [float(v) for v in text.split()]
        else:
            n_bytes = struct.unpack("<Q", base64.b64decode(text[:12]))[0]
            raw = base64.b64decode(text[12:])
            values = list(struct.unpack("<%d%s" % (n_bytes // struct.calcsize(kind), kind),
                                        raw[:n_bytes]))
        name = da.get("Name") or "?"
        arrays[name] = [values[i:i + n_comp] for i in range(0, len(values), n_comp)] \
            if n_comp > 1 else values
    return arrays


def series(out, pvd):
    with open(os.path.join(out, pvd)) as f:
        return [os.path.join(out, p) for p in re.findall(r'file="([^"]+)"', f.read())]


def body_reactions(path):
    """Reaction force summed over the nodes of each body (every node once)."""
    a = read_vtu(path)
    conn, offsets, body = a["connectivity"], a["offsets"], a["body"]
    node_body = {}
    start = 0
    for c, end in enumerate(offsets):
        for n in conn[start:end]:
            node_body[n] = body[c]
        start = end
    sums = {}
    for n, b in node_body.items():
        s = sums.setdefault(b, [0.0, 0.0, 0.0])
        for k in range(3):
            s[k] += a["reaction_force"][n][k]
    return sums


def residuals(step):
    return [it["residual_norm"] for it in step["iterations"][1:]]


def order(r):
    r = [x for x in r if x > ROUND_OFF]
    if len(r) < 3:
        return float("nan")
    return math.log(r[-1] / r[-2]) / math.log(r[-2] / r[-3])


def check(mortise, out, source):
    """Runs `source` into `out` and checks it; returns (failures, final normal force)."""
    subprocess.run([mortise, "run", source, "-o", out], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    failures = []
    if summary["status"] != "ok":
        failures.append(f"status {summary['status']}")
    results = series(out, "results.pvd")[1:]  # [0] is the initial state
    interface = series(out, "interface_edges.pvd")[1:]  # [0] is the initial state, as above
    first = None
    orders, constants, spreads = [], [], []
    for step, res, ifc in zip(summary["steps"], results, interface):
        n = step["step"]
        c = [i for i in step["interfaces"] if i["name"] == "edges"][0]
        if step.get("cutbacks", 0):
            failures.append(f"step {n}: {step['cutbacks']} cutbacks")
        if c["max_penetration"] > 1e-8 * H:
            failures.append(f"step {n}: penetration {c['max_penetration']}")
        f = c["slave_contact_force"]
        scale = max(abs(f[2]), 1.0)
        if max(abs(a + b) for a, b in zip(f, c["master_contact_force"])) > 1e-10 * scale:
            failures.append(f"step {n}: slave and master forces differ")
        sums = body_reactions(res)
        low, up = sums[1], sums[2]  # bodies in input order: 1 lower, 2 upper
        if abs(f[2] + up[2]) > 1e-8 * scale or abs(f[2] - low[2]) > 1e-8 * scale:
            failures.append(f"step {n}: contact force {f[2]} vs reactions {-up[2]} (upper), "
                            f"{low[2]} (lower)")
        if max(abs(f[0]), abs(f[1])) > 1e-8 * scale:
            failures.append(f"step {n}: tangential contact force {f[0]}, {f[1]}")
        r = residuals(step)
        if c["active_nodes"] == 0:
            continue
        first = first or n
        a = read_vtu(ifc)
        cls, status, lt = a["multiplier_class"], a["active"], a["line_traction"]
        active = [k for k in range(len(cls)) if status[k] > 0.5]
        if any(cls[k] < 2 for k in active):
            failures.append(f"step {n}: surface nodes active")
        # The slave edge: the lowest line of nodes (y = 0); its inner nodes are line nodes.
        z_edge = min(x[2] for x in a["Points"])
        inner = [k for k in range(len(cls)) if cls[k] == 2 and a["Points"][k][2] < z_edge + 1e-6
                 and abs(a["Points"][k][1]) < 1e-6]
        if len(inner) < 3 or any(status[k] < 0.5 for k in inner):
            failures.append(f"step {n}: the inner edge nodes {inner} are not all active")
        loads = [math.sqrt(sum(v * v for v in lt[k])) for k in active if cls[k] == 2]
        spread = (max(loads) - min(loads)) / max(loads)
        spreads.append(spread)
        if not spread <= SPREAD:
            failures.append(f"step {n}: line traction {min(loads)} ... {max(loads)}")
        if abs(c["line_traction_max"] - c["line_traction_min"]) > SPREAD * c["line_traction_max"]:
            failures.append(f"step {n}: summary line traction spread")
        o = order(r)
        if not math.isnan(o):
            orders.append(o)
        rr = [x for x in r if x > ROUND_OFF]
        constants += [rr[i + 1] / rr[i] ** 2 for i in range(len(rr) - 1)]
        if len(r) > 5:
            failures.append(f"step {n}: {len(r)} iterations")
    last = [i for i in summary["steps"][-1]["interfaces"] if i["name"] == "edges"][0]
    best = max(orders) if orders else float("nan")
    print(f"first contact step {first}, final contact force "
          f"{last['slave_contact_force'][2]:.8g}, line load {last['line_traction_max']:.8g} "
          f"(largest relative spread {max(spreads) if spreads else float('nan'):.1e}), "
          f"max penetration {max(s['interfaces'][0]['max_penetration'] for s in summary['steps']):.1e}, "
          f"Newton order {best:.2f}, r_k+1/r_k^2 in [{min(constants):.2e}, {max(constants):.2e}]")
    if first is None:
        failures.append("no contact")
    if not best > 1.6:
        failures.append(f"Newton order {best:.2f}")
    return failures, last["slave_contact_force"][2]


# The faces beside each edge that may form the contact sides (images of the box faces): slave
# one or both of the upper cube's two lower faces, master one or both of the lower cube's two
# upper faces.
SLAVE_CHOICES = ["[upper.ymin, upper.zmin]", "upper.ymin", "upper.zmin"]
MASTER_CHOICES = ["[lower.ymax, lower.zmax]", "lower.ymax", "lower.zmax"]
INTERFACE = "slave: [upper.ymin, upper.zmin], master: [lower.ymax, lower.zmax]"


def main(argv):
    global SPREAD
    face_choices = "--face-choices" in argv
    argv = [a for a in argv if a != "--face-choices"]
    if "--spread" in argv:
        i = argv.index("--spread")
        SPREAD = float(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    if len(argv) not in (3, 4):
        sys.exit(__doc__)
    mortise, out = argv[1], argv[2]
    here = os.path.dirname(os.path.abspath(__file__))
    source = argv[3] if len(argv) == 4 else os.path.join(here, "edge_to_edge_parallel.yaml")
    if not face_choices:
        failures, _ = check(mortise, out, source)
    else:
        # Every choice of faces beside the two edges (9 runs): each passes every check, and all
        # give the same normal force (to 1e-10): the ridges' normals come from the bodies, not
        # from the faces the contact sides happen to hold.
        with open(source) as f:
            text = f.read()
        if INTERFACE not in text:
            sys.exit(f"{source}: no interface line '{INTERFACE}' to vary")
        os.makedirs(out, exist_ok=True)
        failures, forces = [], {}
        for slave in SLAVE_CHOICES:
            for master in MASTER_CHOICES:
                name = (slave + "_" + master).translate(str.maketrans("", "", "[], "))
                variant = os.path.join(out, name + ".yaml")
                with open(variant, "w") as f:
                    f.write(text.replace(INTERFACE, f"slave: {slave}, master: {master}"))
                print(f"slave {slave}, master {master}: ", end="")
                found, force = check(mortise, os.path.join(out, name), variant)
                failures += [f"slave {slave}, master {master}: {m}" for m in found]
                forces[name] = force
        reference = forces[next(iter(forces))]
        for name, force in forces.items():
            if abs(force - reference) > 1e-10 * abs(reference):
                failures.append(f"{name}: normal force {force!r} != {reference!r}")
    for msg in failures:
        print("FAIL:", msg)
    if not failures:
        print("parallel edges: all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
