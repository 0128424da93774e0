#!/usr/bin/python3
"""Runs Mortise's libFuzzer targets (fuzz/, docs/reliability.md "Coverage-guided fuzzing").

For each target: a seed corpus is assembled in BUILD/fuzz_corpus/<target>/seeds from the
repository's files, and the target runs on a fresh working corpus for a bounded time (or number
of executions), with AddressSanitizer (leaks included), UndefinedBehaviorSanitizer and a
per-input timeout. Crashing inputs are saved as BUILD/fuzz_artifacts/<target>-crash-... .

  yaml_input  examples/*/*.yaml (their `file:` paths made absolute, so that the mesh files
              exist) and tests/data/fuzz_regressions/*.yaml
  gmsh_msh    tests/data/gmsh/*.msh, examples/**/*.msh and tests/data/fuzz_regressions/*.msh
  exodus      tests/data/exodus/*.exo, examples/**/*.exo and tests/data/fuzz_regressions/*.exo

Exit code 0 when every target ran without a finding, 1 otherwise (the findings are listed),
64 on a bad command line.

  scripts/fuzz_targets.py                       # what `make fuzz` runs: 30 s per target
  scripts/fuzz_targets.py --time 600 exodus     # a longer session of one target
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGETS = ("yaml_input", "gmsh_msh", "exodus")
MAX_SEED = 256 << 10  # larger files slow every mutation down and add little


def resolve_files(text, folder):
    """The `file:` paths of an example made absolute (the corpus lives elsewhere)."""
    return re.sub(r"(file:\s*)([^\s,}#]+)",
                  lambda m: m.group(1) + str((folder / m.group(2)).resolve()), text)


def seeds(target):
    """(name, bytes) of the seed corpus of a target."""
    regressions = ROOT / "tests" / "data" / "fuzz_regressions"
    out = []
    if target == "yaml_input":
        for path in sorted((ROOT / "examples").glob("*/*.yaml")):
            out.append((f"{path.parent.name}_{path.name}",
                        resolve_files(path.read_text(), path.parent).encode()))
        files = sorted(regressions.glob("*.yaml"))
    elif target == "gmsh_msh":
        files = sorted((ROOT / "tests" / "data" / "gmsh").glob("*.msh")) + sorted(
            (ROOT / "examples").glob("**/*.msh")) + sorted(regressions.glob("*.msh"))
    else:
        files = sorted((ROOT / "tests" / "data" / "exodus").glob("*.exo")) + sorted(
            (ROOT / "examples").glob("**/*.exo")) + sorted(regressions.glob("*.exo"))
    for path in files:
        if path.stat().st_size <= MAX_SEED:
            out.append((f"{path.parent.name}_{path.name}", path.read_bytes()))
    return out


def stat(text, name):
    m = re.search(rf"stat::{name}:\s*(\d+)", text)
    return int(m.group(1)) if m else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("targets", nargs="*", default=list(TARGETS),
                        help=f"targets to run (default: all of {', '.join(TARGETS)})")
    parser.add_argument("--build", type=Path, default=ROOT / "build" / "fuzz",
                        help="the fuzz preset's build folder (holding bin/fuzz_<target>)")
    parser.add_argument("--time", type=int, default=30, help="seconds per target")
    parser.add_argument("--runs", type=int, default=-1,
                        help="executions per target (default: unbounded, up to --time)")
    parser.add_argument("--seed", type=int, default=1, help="libFuzzer's random seed")
    parser.add_argument("--timeout", type=int, default=20, help="seconds per input")
    try:
        args = parser.parse_args()
    except SystemExit as e:
        sys.exit(0 if e.code == 0 else 64)
    unknown = [t for t in args.targets if t not in TARGETS]
    if unknown:
        print(f"fuzz_targets: unknown target(s) {', '.join(unknown)}", file=sys.stderr)
        sys.exit(64)

    build = args.build.resolve()
    env = dict(os.environ,
               ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
               # libgmsh and libnetcdf are not instrumented; the suppressions are theirs only.
               LSAN_OPTIONS=f"suppressions={ROOT / '.ci' / 'lsan_fuzz.supp'}:print_suppressions=0",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1",
               OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    findings, rows = [], []
    for target in args.targets:
        binary = build / "bin" / f"fuzz_{target}"
        if not os.access(binary, os.X_OK):
            print(f"fuzz_targets: {binary} is not built (cmake --build --preset fuzz)",
                  file=sys.stderr)
            sys.exit(64)
        corpus = build / "fuzz_corpus" / target
        shutil.rmtree(corpus, ignore_errors=True)
        (corpus / "seeds").mkdir(parents=True)
        (corpus / "work").mkdir()
        for name, data in seeds(target):
            (corpus / "seeds" / name).write_bytes(data)
        artifacts = build / "fuzz_artifacts"
        artifacts.mkdir(exist_ok=True)
        command = [str(binary), str(corpus / "work"), str(corpus / "seeds"),
                   f"-max_total_time={args.time}", f"-runs={args.runs}", f"-seed={args.seed}",
                   f"-timeout={args.timeout}", "-rss_limit_mb=4096", "-print_final_stats=1",
                   f"-artifact_prefix={artifacts}/{target}-"]
        print(f"== {target}: {' '.join(command)}", flush=True)
        start = time.monotonic()
        process = subprocess.run(command, env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, cwd=corpus)
        elapsed = time.monotonic() - start
        output = process.stdout.decode(errors="replace")
        (build / f"fuzz_{target}.log").write_text(output)
        runs = stat(output, "number_of_executed_units")
        per_second = stat(output, "average_exec_per_sec")
        coverage = re.findall(r"cov: (\d+) ft: (\d+) corp: (\d+)", output)
        cov = f"cov {coverage[-1][0]}, features {coverage[-1][1]}, corpus {coverage[-1][2]}" \
            if coverage else "no coverage line"
        rows.append((target, process.returncode, runs, per_second, elapsed, cov))
        print(f"   exit {process.returncode}, {runs} runs, {per_second} exec/s, "
              f"{elapsed:.1f} s, {cov}", flush=True)
        if process.returncode != 0:
            tail = "\n".join(output.splitlines()[-60:])
            print(tail)
            findings.append(f"{target}: exit code {process.returncode} "
                            f"(log {build / f'fuzz_{target}.log'}, artifacts {artifacts})")
    print("fuzz_targets: " + "; ".join(
        f"{t}: {r} runs, {s} exec/s, {e:.0f} s" for t, _, r, s, e, _ in rows))
    for f in findings:
        print(f"  FINDING {f}")
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
