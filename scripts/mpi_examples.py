#!/usr/bin/env python3
"""Every example with checks on 1, 2 and 3 MPI processes (issue 12, item 5).

For each examples/*/*.yaml that has checks: runs it without mpirun, then under
`mpirun -np 2` and `-np 3` (oversubscribed), each with the example's own linear solver and,
with --linear, with that one instead; requires every run to pass its checks and every column of
globals.csv (reactions, interface forces, active sets, per step) to agree with the one-process
run to 1e-10 of the largest magnitude of its quantity (quantities that are zero to round-off:
1e-13 of the run's largest global value, + 1e-12). Prints a table
(Markdown with --markdown) and exits non-zero if any run fails or disagrees.

    make mpi-examples                      # the examples' own solvers, then mumps
    /usr/bin/python3 scripts/mpi_examples.py --linear gamg --only cantilever
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent


def examples(only):
    for path in sorted((ROOT / "examples").glob("*/*.yaml")):
        with open(path) as f:
            doc = yaml.safe_load(f)
        if not isinstance(doc, dict) or not doc.get("checks"):
            continue
        if only and not any(o in str(path) for o in only):
            continue
        yield path, doc


def run(binary, input_path, out, processes):
    cmd = []
    if processes > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(processes)]
    cmd += [str(binary), "run", str(input_path), "-o", str(out)]
    start = time.time()
    with open(str(out) + ".log", "w") as log:
        code = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    return code, time.time() - start


def globals_table(out):
    with open(out / "globals.csv") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


def quantity(name):
    return name[:-2] if len(name) > 2 and name[-2] == "_" and name[-1] in "xyz" else name


def disagreement(reference, other):
    """Largest |difference| / tolerance over all columns and steps (<= 1: agrees)."""
    names, ref = reference
    names2, rows = other
    if names != names2 or len(rows) != len(ref):
        return float("inf")
    worst = 0.0
    # zero-to-round-off quantities: 1e-13 of the run's largest global value
    floor = 1e-13 * max((abs(v) for r in ref for v in r), default=0.0) + 1e-12
    for c, name in enumerate(names):
        scale = max((abs(r[k]) for r in ref for k, n in enumerate(names)
                     if quantity(n) == quantity(name)), default=0.0)
        for r0, r1 in zip(ref, rows):
            worst = max(worst, abs(r1[c] - r0[c]) / (1e-10 * scale + floor))
    return worst


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--binary", default=str(ROOT / "build/release/bin/mortise"))
    parser.add_argument("--linear", action="append", default=[],
                        help="also run with this solver.linear (repeatable)")
    parser.add_argument("--only", action="append", default=[], help="examples whose path has this")
    parser.add_argument("--processes", default="2,3")
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--keep", help="keep the runs in this directory")
    args = parser.parse_args()
    if shutil.which("mpirun") is None:
        sys.exit("mpirun not found: run scripts/setup.sh")
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="mortise_mpi_examples_"))
    work.mkdir(parents=True, exist_ok=True)
    counts = [int(p) for p in args.processes.split(",")]
    results, failed = [], False
    env_threads = {"OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}
    os.environ.update(env_threads)
    for path, doc in examples(args.only):
        for linear in [None] + args.linear:
            name = path.stem + ("" if linear is None else "_" + linear)
            case = work / name
            case.mkdir(exist_ok=True)
            input_path = path
            if linear is not None:
                doc2 = dict(doc)
                doc2["solver"] = dict(doc.get("solver") or {})
                doc2["solver"]["linear"] = linear
                input_path = case / (name + ".yaml")
                with open(input_path, "w") as f:
                    yaml.safe_dump(doc2, f)
                # relative mesh files and output directories resolve against the input's folder
                for extra in path.parent.iterdir():
                    if extra.suffix in (".geo", ".msh", ".exo") and not (case / extra.name).exists():
                        (case / extra.name).symlink_to(extra)
            row = {"example": str(path.relative_to(ROOT / "examples")),
                   "linear": linear or (doc.get("solver") or {}).get("linear", "auto")}
            code1, seconds = run(args.binary, input_path, case / "np1", 1)
            row["np1"] = f"{seconds:.1f} s" if code1 == 0 else f"exit {code1}"
            ok = True
            reference = globals_table(case / "np1") if code1 == 0 else None
            for n in counts:
                code, seconds = run(args.binary, input_path, case / f"np{n}", n)
                if code != 0 or code1 != 0:
                    # An example that fails on purpose (meshtying_patch_no_modification: the
                    # singular system without the crosspoint modification) must fail alike.
                    row[f"np{n}"] = f"exit {code}" + (" (as np1)" if code == code1 else "")
                    ok = ok and code == code1
                    continue
                with open(case / f"np{n}" / "summary.json") as f:
                    s = json.load(f)
                bad_checks = [c["name"] for c in s["checks"] if not c["passed"]]
                d = disagreement(reference, globals_table(case / f"np{n}")) if reference else float("inf")
                agree = d <= 1.0 and not bad_checks and s["processes"] == n
                ok = ok and agree
                row[f"np{n}"] = f"{seconds:.1f} s" + ("" if agree else f" DIFFERS ({d:.2g})")
            row["ok"] = ok
            failed = failed or not ok
            results.append(row)
            print(("PASS " if ok else "FAIL ") + json.dumps(row), flush=True)
    cols = ["example", "linear", "np1"] + [f"np{n}" for n in counts] + ["ok"]
    if args.markdown:
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in results:
            print("| " + " | ".join(str(r.get(c, "")) for c in cols) + " |")
    print(f"{sum(r['ok'] for r in results)} of {len(results)} agree; runs kept in {work}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
