#!/usr/bin/env python3
"""Compares two Mortise runs of the same contact problem solved two ways (typically
`solution: condensation` and `solution: saddle_point`, docs/contact.md).

    compare_contact_runs.py DIR_A DIR_B [--tol REL] [--run MORTISE INPUT]

DIR_A, DIR_B: output directories. With --run, INPUT is run twice first, as given (DIR_A) and with
`solution: saddle_point` added to every contact interface (DIR_B; the variant is written to
DIR_B.yaml, so INPUT must not refer to files by relative paths). The interfaces must be written
as flow maps `{..., type: contact, ...}` without a `solution` key.

Per step and contact interface: the same active set (contact_status), and the same
multipliers (lagrange_multiplier), line loads (line_traction), point forces (point_force),
tractions (contact_traction) and displacements to REL (default 1e-10) relative to each field's
largest value, the same number of Newton iterations per step (+-1) and, at the last step, the
convergence order of both. Exit code 1 on any difference.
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


def read_vtu(path):
    """Point arrays of a Mortise .vtu (base64 'binary' or ascii, UInt64 header)."""
    root = ET.parse(path).getroot()
    arrays = {}
    for da in root.iter("DataArray"):
        n_comp = int(da.get("NumberOfComponents", "1"))
        kind = {"Float64": "d", "Float32": "f", "Int32": "i", "Int64": "q", "UInt8": "B"}.get(
            da.get("type"))
        if kind is None:
            continue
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
            if n_comp > 1 else [[v] for v in values]
    return arrays


def series(out, pvd):
    with open(os.path.join(out, pvd)) as f:
        return [os.path.join(out, p) for p in re.findall(r'file="([^"]+)"', f.read())]


def residuals(step):
    return [it["residual_norm"] for it in step.get("iterations", []) if "residual_norm" in it]


def order(r):
    """Best observed order log(r_k+1 / r_k) / log(r_k / r_k-1), residuals above 5 x the round-off
    plateau (the step's smallest residual) only."""
    best = float("nan")
    floor = 5 * min(r) if r else 0.0
    for k in range(2, len(r)):
        if r[k] > floor and r[k - 1] != r[k - 2]:
            o = math.log(r[k] / r[k - 1]) / math.log(r[k - 1] / r[k - 2])
            best = o if math.isnan(best) else max(best, o)
    return best


def field_difference(a, b):
    scale = max((abs(v) for row in a for v in row), default=0.0)
    diff = max((abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb)), default=0.0)
    return diff / scale if scale > 0 else diff, scale


def compare(dir_a, dir_b, tol):
    failures = []
    with open(os.path.join(dir_a, "summary.json")) as f:
        sa = json.load(f)
    with open(os.path.join(dir_b, "summary.json")) as f:
        sb = json.load(f)
    for s, d in ((sa, dir_a), (sb, dir_b)):
        if s["status"] != "ok":
            failures.append(f"{d}: status {s['status']}")
    if len(sa["steps"]) != len(sb["steps"]):
        failures.append(f"{len(sa['steps'])} vs {len(sb['steps'])} steps")
    names = [i["name"] for i in sa["steps"][0]["interfaces"] if "active_nodes" in i] \
        if sa["steps"] else []
    worst = {}
    for step_a, step_b in zip(sa["steps"], sb["steps"]):
        n = step_a["step"]
        ia, ib = len(residuals(step_a)), len(residuals(step_b))
        if abs(ia - ib) > 1:
            failures.append(f"step {n}: {ia} vs {ib} Newton iterations")
    res_a, res_b = series(dir_a, "results.pvd"), series(dir_b, "results.pvd")
    for k, (ra, rb) in enumerate(zip(res_a, res_b)):
        d, _ = field_difference(read_vtu(ra)["displacement"], read_vtu(rb)["displacement"])
        worst["displacement"] = max(worst.get("displacement", 0.0), d)
        if d > tol:
            failures.append(f"output {k}: displacements differ by {d:.2e} (relative)")
    force = {name: max(math.sqrt(sum(v * v for v in i["slave_contact_force"]))
                       for st in sa["steps"] for i in st["interfaces"] if i["name"] == name)
             for name in names}
    for name in names:
        for k, (fa, fb) in enumerate(zip(series(dir_a, f"interface_{name}.pvd"),
                                         series(dir_b, f"interface_{name}.pvd"))):
            a, b = read_vtu(fa), read_vtu(fb)
            if a["contact_status"] != b["contact_status"]:
                failures.append(f"interface {name}, output {k}: active sets differ")
            for field in ("lagrange_multiplier", "line_traction", "point_force",
                          "contact_traction"):
                if field not in a:
                    continue
                d, scale = field_difference(a[field], b[field])
                # A field at round-off against the interface's total force (the line loads of
                # the patch test, the point forces of the edge contact example) is compared
                # absolutely, against the force.
                if scale <= 1e-12 * max(force[name], 1.0):
                    key = field + " (absolute, field ~0)"
                    worst[key] = max(worst.get(key, 0.0), d * scale)
                    if d * scale > tol * max(force[name], 1.0):
                        failures.append(f"interface {name}, output {k}: {field} differs by "
                                        f"{d * scale:.2e}")
                    continue
                worst[field] = max(worst.get(field, 0.0), d)
                if d > tol:
                    failures.append(f"interface {name}, output {k}: {field} differs by {d:.2e} "
                                    f"(relative to {scale:.3e})")
    orders = [max((order(residuals(st)) for st in s["steps"]), key=lambda o: -1 if math.isnan(o)
                  else o, default=float("nan")) for s in (sa, sb)]
    print(f"{dir_a} vs {dir_b}: " + ", ".join(f"{f} {v:.1e}" for f, v in worst.items()) +
          f"; iterations per step {[len(residuals(s)) for s in sa['steps']]} vs "
          f"{[len(residuals(s)) for s in sb['steps']]}; best Newton order "
          + " vs ".join(f"{o:.2f}" for o in orders))
    return failures


def main(argv):
    args = argv[1:]
    tol = 1e-10
    if "--tol" in args:
        i = args.index("--tol")
        tol = float(args[i + 1])
        del args[i:i + 2]
    if "--run" in args:
        i = args.index("--run")
        mortise, source = args[i + 1], args[i + 2]
        del args[i:i + 3]
        if len(args) != 2:
            sys.exit(__doc__)
        with open(source) as f:
            text = f.read()
        if re.search(r"type: contact\b[^}]*solution:", text):
            sys.exit(f"{source}: a contact interface sets `solution`")
        variant_text, n = re.subn(r"type: contact\b", "type: contact, solution: saddle_point", text)
        if n == 0:
            sys.exit(f"{source}: no `type: contact` interface")
        variant = args[1].rstrip("/") + ".yaml"
        os.makedirs(os.path.dirname(os.path.abspath(variant)), exist_ok=True)
        with open(variant, "w") as f:
            f.write(variant_text)
        for inp, out in ((source, args[0]), (variant, args[1])):
            subprocess.run([mortise, "run", inp, "-o", out], check=True,
                           stdout=subprocess.DEVNULL)
    if len(args) != 2:
        sys.exit(__doc__)
    failures = compare(args[0], args[1], tol)
    for msg in failures:
        print("FAIL:", msg)
    if not failures:
        print("same solution")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
