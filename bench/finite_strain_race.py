#!/usr/bin/python3
"""Finite strain, Mortise against CalculiX: a St. Venant-Kirchhoff cantilever on identical meshes.

    python3 bench/finite_strain_race.py                  # 80 x 20 x 20 hex8, 105,840 equations
    python3 bench/finite_strain_race.py --cells 40 10 10 # a quick one (about 14k equations)
    python3 bench/finite_strain_race.py --mortise-linear gamg

A beam [0, 10] x [0, 2.5] x [0, 2.5] of hex8 (full integration in both codes: CalculiX C3D8),
E = 1000, nu = 0.3, St. Venant-Kirchhoff (CalculiX: *ELASTIC under NLGEOM), clamped at x = 0;
the end face x = 10 is moved by w = 2.5 in z (a quarter of the length: large rotations) in 5
equal increments, each started from the extrapolation of the last two (CalculiX's default;
Mortise: steps.predictor: extrapolate, --predictor none for its default). Both codes run one after the other on one thread under /usr/bin/time -v.
Recorded: wall and CPU time, peak memory, Newton iterations, and the clamp's total reaction
force in z (CalculiX: the *NODE PRINT of RF; Mortise: its check quantity), whose relative
difference measures how far apart the two answers are (same element, same material law, same
mesh: it is the solvers' tolerance). Equal tolerances: CalculiX's *CONTROLS, PARAMETERS=FIELD
R = 1e-8 (residual / average force), C = 1e-6 (correction / increment); Mortise residual_rel
1e-8.
"""
import argparse
import json
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scaling_study as study  # noqa: E402

ROOT = study.ROOT
L, H = 10.0, 2.5
E, NU, W, STEPS = 1000.0, 0.3, 2.5, 5


def mortise_yaml(n, linear, predictor):
    return (f'title: "finite strain race, SVK cantilever {n[0]} x {n[1]} x {n[2]}"\n'
            f"mesh:\n  - name: beam\n    box: {{min: [0, 0, 0], max: [{L}, {H}, {H}], "
            f"divisions: {list(n)}, element: hex8}}\n"
            f"materials:\n  svk: {{model: saint_venant_kirchhoff, E: {E}, nu: {NU}}}\n"
            "bodies:\n  beam: {blocks: [beam.box], material: svk}\n"
            "boundary_conditions:\n  - {set: beam.xmin, components: [x, y, z], value: 0}\n"
            "  - {set: beam.xmax, components: [x, y], value: 0}\n"
            f"  - {{set: beam.xmax, components: [z], value: {{table: [[0, 0], [1, {W}]]}}}}\n"
            f"steps: {{end_time: 1.0, n_steps: {STEPS}, predictor: {predictor}}}\n"
            "solver:\n" + (f"  linear: {linear}\n" if linear else "") +
            "  newton: {residual_rel: 1.0e-8, residual_abs: 1.0e-9}\n"
            "output: {vtu: false}\n"
            "checks:\n  - {name: clamp_reaction_z, quantity: reaction, component: z, "
            "set: beam.xmin, expect: 0, abs_tol: 1.0e30}\n")


def calculix_inp(n):
    b = study.Box("beam", (0, 0, 0), (L, H, H), n)
    out = ["*HEADING", "finite strain race, SVK cantilever", "*NODE"]

    def node(i, j, k):
        return 1 + i + (n[0] + 1) * (j + (n[1] + 1) * k)

    out += study.c3d8_node_lines(b, node)
    out.append("*ELEMENT, TYPE=C3D8, ELSET=EALL")
    out += study.c3d8_element_lines(b, node, lambda i, j, k: 1 + i + n[0] * (j + n[1] * k))
    out += study.nset_lines("CLAMP", (node(0, j, k) for k in range(n[2] + 1)
                                      for j in range(n[1] + 1)))
    out += study.nset_lines("TIP", (node(n[0], j, k) for k in range(n[2] + 1)
                                    for j in range(n[1] + 1)))
    out += ["*MATERIAL, NAME=SVK", "*ELASTIC", f"{E}, {NU}", "*SOLID SECTION, ELSET=EALL, "
            "MATERIAL=SVK", "*BOUNDARY", "CLAMP,1,3", "TIP,1,2",
            # 5 fixed increments of 0.2 (no automatic incrementation), as Mortise's steps
            "*STEP, NLGEOM, INC=100", "*STATIC, DIRECT", f"{1.0 / STEPS}, 1.0",
            # Convergence at a tolerance like Mortise's (residual 1e-8 of the average force;
            # the defaults, 0.005 and 0.02, stop after about 2 iterations an increment)
            "*CONTROLS, PARAMETERS=FIELD", "1.e-8,1.e-6",
            "*BOUNDARY", f"TIP,3,3,{W}", "*NODE PRINT, NSET=CLAMP, TOTALS=ONLY", "RF",
            "*END STEP", ""]
    return "\n".join(out)


def equations(n):
    """Free unknowns: all but the clamp's and the moved end's (every component prescribed)."""
    return 3 * (n[0] + 1) * (n[1] + 1) * (n[2] + 1) - 6 * (n[1] + 1) * (n[2] + 1)


def run_mortise(n, d, exe, linear, predictor, timeout):
    yaml = os.path.join(d, "svk.yaml")
    with open(yaml, "w") as f:
        f.write(mortise_yaml(n, linear, predictor))
    out = os.path.join(d, "mortise_out")
    wall, mem, rc, cpu = study.timed([exe, "run", yaml, "-o", out], d,
                                     os.path.join(d, "mortise.log"), timeout)
    r = {"code": "mortise", "wall": wall, "cpu": cpu, "peak_mb": mem, "rc": rc}
    try:
        sm = json.load(open(os.path.join(out, "summary.json")))
    except (OSError, ValueError):
        return r
    its = [it for st in sm.get("steps", []) for it in st.get("iterations", [])]
    r["newton_iterations"] = sum(1 for it in its if it.get("linear_seconds", 0) > 0)
    r["reaction_z"] = next(c["measured"] for c in sm["checks"] if c["name"] == "clamp_reaction_z")
    r["status"] = sm.get("status")
    r["linear_solver"] = sm["steps"][-1].get("linear_solver")
    return r


def run_calculix(n, d, timeout):
    with open(os.path.join(d, "svk.inp"), "w") as f:
        f.write(calculix_inp(n))
    log = os.path.join(d, "calculix.log")
    wall, mem, rc, cpu = study.timed(["ccx", "-i", "svk"], d, log, timeout)
    text = open(log, errors="replace").read()
    r = {"code": "calculix", "wall": wall, "cpu": cpu, "peak_mb": mem, "rc": rc}
    r["newton_iterations"] = len(re.findall(r"Factoring the system", text))
    # the totals of the last increment's RF print: "  total force (fx,fy,fz) ... \n  fx fy fz"
    totals = []
    try:
        lines = open(os.path.join(d, "svk.dat")).read().splitlines()
        for a, line in enumerate(lines):
            if "total force" in line:
                for b in lines[a + 1:a + 4]:
                    v = b.split()
                    if len(v) == 3:
                        totals.append(float(v[2]))
                        break
    except OSError:
        pass
    if totals:
        r["reaction_z"] = totals[-1]
    r["status"] = "ok" if rc == 0 and totals and "*ERROR" not in text else "failed"
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, nargs=3, default=[80, 20, 20])
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "finite_strain"))
    ap.add_argument("--mortise", default=os.path.join(ROOT, "build", "release", "bin", "mortise"))
    ap.add_argument("--mortise-linear", default="", help="solver.linear for Mortise (default auto)")
    ap.add_argument("--predictor", default="extrapolate", choices=["extrapolate", "none"],
                    help="Mortise's steps.predictor (CalculiX extrapolates)")
    ap.add_argument("--codes", nargs="+", default=["mortise", "calculix"],
                    choices=["mortise", "calculix"])
    ap.add_argument("--timeout", type=float, default=3600)
    a = ap.parse_args()
    for tool in (["ccx"] if "calculix" in a.codes else []) + ["/usr/bin/time"]:
        if not shutil.which(tool):
            sys.exit(f"finite_strain_race: {tool} not found: run scripts/setup_bench.sh")
    if "mortise" in a.codes and not os.path.exists(a.mortise):
        sys.exit(f"finite_strain_race: {a.mortise} not found: build the release preset")
    n = tuple(a.cells)
    d = os.path.join(os.path.abspath(a.out), "x".join(map(str, n)))
    os.makedirs(d, exist_ok=True)
    print(f"finite_strain_race: {n[0]} x {n[1]} x {n[2]} hex8, {equations(n):,} equations")
    rows = []
    for code in a.codes:
        r = (run_mortise(n, d, os.path.abspath(a.mortise), a.mortise_linear, a.predictor,
                         a.timeout)
             if code == "mortise" else run_calculix(n, d, a.timeout))
        r["equations"] = equations(n)
        rows.append(r)
        print(f"  {code}: {r['wall']:.1f} s wall, {r['cpu']:.1f} s CPU, {r['peak_mb'] or 0:.0f} MB, "
              f"{r.get('newton_iterations')} factorisations, reaction {r.get('reaction_z')}, "
              f"{r.get('status')} {r.get('linear_solver') or ''}", flush=True)
    json.dump(rows, open(os.path.join(d, "results.json"), "w"), indent=1)
    by = {r["code"]: r for r in rows}
    if "mortise" in by and "calculix" in by and by["mortise"].get("reaction_z") and \
            by["calculix"].get("reaction_z"):
        m, c = by["mortise"], by["calculix"]
        print(f"  CPU ratio CalculiX / Mortise {c['cpu'] / m['cpu']:.2f}, wall "
              f"{c['wall'] / m['wall']:.2f}, memory {m['peak_mb'] / c['peak_mb']:.2f}, "
              f"reaction difference {abs(abs(m['reaction_z']) - abs(c['reaction_z'])) / abs(c['reaction_z']):.1e}")


if __name__ == "__main__":
    main()
