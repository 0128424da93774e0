#!/usr/bin/python3
"""Strong scaling on MPI processes (issue 12, item 6): the same problem on 1 and 2 processes.

    python3 bench/process_scaling.py                        # block, tying, contact (~10 min)
    python3 bench/process_scaling.py --cases contact --processes 1 2 --rounds 2
    python3 bench/process_scaling.py --cases block --block-cells 69 --processes 2

Problems (linear elasticity, E = 1000, one load step, solver.linear gamg by default):

* block: a unit cube of n^3 hex8 (--block-cells, default 43: 255,552 equations), bottom clamped,
  pressure 1 on the top (nu = 0.3);
* tying: bench/scaling_study.py's tying case at --tying-s (default 4.5: 279,360 equations);
* contact: its contact patch test at --contact-s (default 5: 254,556 equations).

Each run: `mpirun -np N mortise run` (N = 1 without mpirun), one thread per process
(OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = 1). Recorded from process 0's summary.json: wall time,
the phases (set-up, element assembly, contact evaluation, condensation, linear solver), Krylov
and FGMRES iterations per Newton iteration, and every process's peak memory
(parallel.peak_memory_mb). Rounds alternate the process counts, so that a change of the
machine's load shows as a difference between rounds. Prints a Markdown table.
"""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import scaling_study  # noqa: E402  (the tying and contact inputs)


def block_yaml(n):
    return f"""title: "elastic block, {n}^3 hex8"
mesh:
  - name: block
    box: {{min: [0, 0, 0], max: [1, 1, 1], divisions: [{n}, {n}, {n}], element: hex8}}
materials:
  elastic: {{model: linear_elastic, E: 1000, nu: 0.3}}
bodies:
  block: {{blocks: [block.box], material: elastic}}
boundary_conditions:
  - {{set: block.zmin, components: [x, y, z], value: 0}}
loads:
  - {{type: pressure, side_set: block.zmax, value: 1.0, follower: false}}
steps: {{end_time: 1.0, n_steps: 1}}
solver:
  newton: {{residual_rel: 1.0e-10, residual_abs: 1.0e-11}}
output: {{vtu: false}}
"""


def with_linear(text, linear):
    return text.replace("solver:\n", f"solver:\n  linear: {linear}\n", 1)


def run(exe, yaml_path, out, processes):
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    cmd = []
    if processes > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(processes)]
    cmd += [exe, "run", yaml_path, "-o", out]
    start = time.time()
    with open(out + ".log", "w") as log:
        code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    wall = time.time() - start
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    t = s["timings"]
    iterations = [it for step in s["steps"] for it in step.get("iterations", [])]
    return {
        "processes": processes,
        "exit": code,
        "status": s["status"],
        "wall": wall,
        "setup": t["setup"],
        "solid": t["assembly"]["solid"],
        "interfaces": t["assembly"]["interfaces"],
        "condensation": t["assembly"]["condensation"],
        "linear": t["linear_solver"]["factorisation"] + t["linear_solver"]["solve"],
        "output": t["output"],
        "memory": s.get("parallel", {}).get("peak_memory_mb", [t.get("peak_memory_mb", 0)]),
        # the iterations that solved (the last of a step only checks convergence)
        "krylov": [it["krylov_iterations"] for it in iterations if it["linear_seconds"] > 0],
        "fgmres": [it["fgmres_iterations"] for it in iterations if it["linear_seconds"] > 0],
        "dofs": s["mesh"]["dofs"],
        "backend": s["steps"][-1]["linear_solver"] if s["steps"] else "",
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--exe", default=os.path.join(ROOT, "build/release/bin/mortise"))
    p.add_argument("--cases", nargs="+", default=["block", "tying", "contact"])
    p.add_argument("--processes", nargs="+", type=int, default=[1, 2])
    p.add_argument("--rounds", type=int, default=1)
    p.add_argument("--linear", default="gamg")
    p.add_argument("--block-cells", type=int, default=43)
    p.add_argument("--tying-s", type=float, default=4.5)
    p.add_argument("--contact-s", type=float, default=5)
    p.add_argument("--out", default=os.path.join(ROOT, "results/process_scaling"))
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    inputs = {
        "block": block_yaml(args.block_cells),
        "tying": scaling_study.mortise_yaml("tying", args.tying_s),
        "contact": scaling_study.mortise_yaml("contact", args.contact_s),
    }
    rows = []
    for case in args.cases:
        path = os.path.join(args.out, f"{case}.yaml")
        with open(path, "w") as f:
            f.write(with_linear(inputs[case], args.linear))
        for r in range(args.rounds):
            for n in args.processes:
                out = os.path.join(args.out, f"{case}_np{n}_r{r}")
                res = run(args.exe, path, out, n)
                res.update(case=case, round=r)
                rows.append(res)
                print(json.dumps(res), flush=True)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(rows, f, indent=1)
    print()
    print("| problem | dofs | processes | round | wall (s) | set-up | elements | contact "
          "evaluation | condensation | linear solver | output | peak memory per process (MB) "
          "| Krylov (FGMRES) iterations |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        its = ", ".join(f"{k}" + (f" ({g})" if g else "") for k, g in zip(r["krylov"], r["fgmres"]))
        mem = " + ".join(f"{m:,.0f}" for m in r["memory"])
        ok = "" if r["status"] == "ok" else f" **{r['status']}**"
        print(f"| {r['case']}{ok} | {r['dofs']:,} | {r['processes']} | {r['round'] + 1} | "
              f"{r['wall']:.1f} | {r['setup']:.2f} | {r['solid']:.2f} | {r['interfaces']:.2f} | "
              f"{r['condensation']:.2f} | {r['linear']:.2f} | {r['output']:.2f} | {mem} | {its} |")
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
