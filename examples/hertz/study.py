#!/usr/bin/env python3
"""Hertz refinement study: runs hertz.yaml at several mesh size factors, fits the contact
pressure of each run to p(r) = p0 sqrt(1 - r^2/a^2) and compares a and p0 with Hertz's values.

    python3 examples/hertz/study.py [--mortise build/release/bin/mortise] [--factors 1.6 1.25 1.0]

Writes hertz_study.json and, with matplotlib, hertz_pressure.png (pressure profiles against the
analytic curve) into the output directory (default results/hertz_study)."""
import argparse
import base64
import json
import math
import pathlib
import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

HERE = pathlib.Path(__file__).resolve().parent
E, NU, EB, R, F = 200.0, 0.3, 2.0e6, 8.0, 10.0
E_STAR = 1.0 / ((1 - NU**2) / E + (1 - NU**2) / EB)
A_EXACT = (3 * F * R / (4 * E_STAR)) ** (1 / 3)
P0_EXACT = 3 * F / (2 * math.pi * A_EXACT**2)


def read_vtu(path):
    """Point arrays and points of a Mortise .vtu (base64 'binary' or ascii, UInt64 header)."""
    root = ET.parse(path).getroot()
    arrays = {}
    for da in root.iter("DataArray"):
        n_comp = int(da.get("NumberOfComponents", "1"))
        kind = {"Float64": "d", "Int32": "i", "Int64": "q", "UInt8": "B"}[da.get("type")]
        text = (da.text or "").strip()
        if da.get("format") == "ascii":
            values = [float(v) for v in text.split()]
        else:
            # The UInt64 byte count and the data are encoded separately (12 characters first).
            n_bytes = struct.unpack("<Q", base64.b64decode(text[:12]))[0]
            raw = base64.b64decode(text[12:])
            values = list(struct.unpack("<%d%s" % (n_bytes // struct.calcsize(kind), kind),
                                        raw[:n_bytes]))
        name = da.get("Name") or "?"
        arrays[name] = [values[i:i + n_comp] for i in range(0, len(values), n_comp)] \
            if n_comp > 1 else values
    return arrays


def last_vtu(pvd):
    files = re.findall(r'file="([^"]+)"', pvd.read_text())
    return pvd.parent / files[-1]


def fit(arrays):
    """Least-squares fit of p^2 = p0^2 - (p0^2/a^2) r^2 over the active nodes (`active`: the
    nodes whose constraint is enforced; `contact_status` also marks the nodes beside them that
    carry a share of their force on quadratic faces, whose pressures belong to no radius)."""
    rows = []
    for x, u, p, s in zip(arrays["Points"], arrays["displacement"], arrays["contact_pressure"],
                          arrays["active"]):
        if s == 1 and p > 0:
            r2 = (x[0] + u[0]) ** 2 + (x[1] + u[1]) ** 2
            rows.append((r2, p * p))
    n = len(rows)
    sx = sum(r for r, _ in rows); sy = sum(q for _, q in rows)
    sxx = sum(r * r for r, _ in rows); sxy = sum(r * q for r, q in rows)
    slope = (n * sxy - sx * sy) / (n * sxx - sx * sx)
    icpt = (sy - slope * sx) / n
    p0 = math.sqrt(icpt)
    a = math.sqrt(-icpt / slope)
    peak = max(arrays["contact_pressure"])
    profile = sorted((math.sqrt(r2), math.sqrt(q)) for r2, q in rows)
    return {"active_nodes": n, "a": a, "p0_fit": p0, "p_max": peak, "profile": profile}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mortise", default=str(HERE.parents[1] / "build/release/bin/mortise"))
    ap.add_argument("--factors", type=float, nargs="+", default=[1.6, 1.25, 1.0])
    ap.add_argument("-o", "--output", default="results/hertz_study")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 unless the contact radius error falls with every refinement "
                         "and the finest peak pressure is within 1 %% of Hertz's")
    ap.add_argument("--no-plot", action="store_true")
    args = ap.parse_args()
    out = pathlib.Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    base = (HERE / "hertz.yaml").read_text()
    results = []
    for f in args.factors:
        text = base.replace("size_factor: 1.0", "size_factor: %g" % f)
        text = text.replace("file: ball.geo", "file: %s" % (HERE / "ball.geo"))
        inp = out / ("hertz_%g.yaml" % f)
        inp.write_text(text)
        run_dir = out / ("run_%g" % f)
        proc = subprocess.run([args.mortise, "run", str(inp), "-o", str(run_dir)],
                              capture_output=True, text=True)
        if proc.returncode not in (0, 1):  # 1: a check failed, still measured
            sys.exit("mortise failed for factor %g:\n%s%s" % (f, proc.stdout, proc.stderr))
        summary = json.loads((run_dir / "summary.json").read_text())
        r = fit(read_vtu(last_vtu(run_dir / "interface_contact.pvd")))
        r.update(factor=f, dofs=summary["mesh"]["dofs"],
                 a_error=abs(r["a"] - A_EXACT) / A_EXACT,
                 p0_error=abs(r["p0_fit"] - P0_EXACT) / P0_EXACT,
                 p_max_error=abs(r["p_max"] - P0_EXACT) / P0_EXACT,
                 newton=[len(s["iterations"]) - 1 for s in summary["steps"]])
        results.append(r)
        print("factor %-5g dofs %6d  active %4d  a %.5f (err %.2e)  p0 %.4f (err %.2e)  "
              "p_max %.4f (err %.2e)  Newton %s" % (f, r["dofs"], r["active_nodes"], r["a"],
              r["a_error"], r["p0_fit"], r["p0_error"], r["p_max"], r["p_max_error"],
              r["newton"]))
    (out / "hertz_study.json").write_text(json.dumps(
        {"a_exact": A_EXACT, "p0_exact": P0_EXACT,
         "runs": [{k: v for k, v in r.items() if k != "profile"} for r in results]}, indent=2))
    if args.check:
        errors = [r["a_error"] for r in results]
        falling = all(e1 < e0 for e0, e1 in zip(errors, errors[1:]))
        ok = falling and results[-1]["p_max_error"] < 0.01 and results[-1]["p0_error"] < 0.01
        print("check: contact radius errors %s %s; finest p0 errors %.2e (fit), %.2e (max): %s" % (
            ", ".join("%.2e" % e for e in errors), "falling" if falling else "NOT falling",
            results[-1]["p0_error"], results[-1]["p_max_error"], "PASS" if ok else "FAIL"))
        if not ok:
            sys.exit(1)
    if args.no_plot:
        return
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not found: no plot")
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    rr = [A_EXACT * i / 200 for i in range(201)]
    ax.plot(rr, [P0_EXACT * math.sqrt(max(0.0, 1 - (x / A_EXACT) ** 2)) for x in rr], "k-",
            label="Hertz")
    for r, m in zip(results, "os^vd"):
        ax.plot([p[0] for p in r["profile"]], [p[1] for p in r["profile"]], m, ms=3,
                label="factor %g (%d dofs)" % (r["factor"], r["dofs"]))
    ax.set_xlabel("r"); ax.set_ylabel("contact pressure"); ax.legend(); ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "hertz_pressure.png", dpi=120)
    print("wrote", out / "hertz_pressure.png")


if __name__ == "__main__":
    main()
