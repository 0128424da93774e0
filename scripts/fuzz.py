#!/usr/bin/python3
"""Mutation fuzzing of the `mortise` program's readers (docs/reliability.md, "Fuzzing").

Feeds `mortise check` (and `mortise run` for a subset) inputs derived from the repository's own:

  yaml    the examples' YAML inputs (examples/*/*.yaml): lines deleted, duplicated or swapped,
          YAML tokens inserted, numbers and words replaced, the file truncated;
  msh41   tests/data/gmsh/cube_41.msh (Gmsh 4.1 ASCII): the same line and token mutations, with
          node and element tags, counts and entity tags replaced by boundary values;
  msh22   tests/data/gmsh/cube_22.msh (Gmsh 2.2 ASCII), the same;
  exodus  an Exodus II mesh written by `mortise run` of a box at start-up: bytes flipped,
          overwritten, inserted, the file truncated;
  regressions  every file of tests/data/fuzz_regressions/ (inputs that crashed Mortise once).

A mutant fails the run when the program dies of a signal (a crash), when `check` does not
finish within --timeout seconds or a `run` does not stop within a grace period after SIGINT
(a hang), when the exit code is not one `mortise` documents for that command (check: 0, 3, 4;
run: 0 to 4, and 130 after our SIGINT), or when a summary.json a run leaves is not valid JSON.
Everything is deterministic for a given --seed; --time-limit bounds the whole run (mutants not
reached are reported as skipped, which is not a failure). Failing inputs are saved into
--save DIR with the program's output. Exit code: 0 when nothing failed, 1 otherwise, 64 on a
bad command line.

  scripts/fuzz.py --mortise build/release/bin/mortise              # the CTest test's settings
  scripts/fuzz.py --mortise ... --count 400 --time-limit 600 --seed 7   # a longer session
"""

import argparse
import concurrent.futures
import json
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CHECK_CODES = {0, 3, 4}
RUN_CODES = {0, 1, 2, 3, 4}
INTERRUPTED = 130
MEMORY_LIMIT = 4 << 30  # address space per process: a huge mesh must fail with exit 4, not OOM

# Examples whose `check` takes well under a second (the others mesh or set up for longer).
YAML_SEEDS = [
    "cantilever/cantilever.yaml",
    "uniaxial_tension_svk/uniaxial_tension_svk.yaml",
    "uniaxial_compression_neohooke/uniaxial_compression_neohooke.yaml",
    "meshtying_patch/meshtying_patch_hex8.yaml",
    "meshtying_patch/meshtying_patch_tet10.yaml",
    "meshtying_patch/meshtying_patch_mixed.yaml",
    "contact_patch/contact_patch_hex8.yaml",
    "contact_patch/contact_patch_tet4.yaml",
    "gmsh_uniaxial/gmsh_uniaxial.yaml",
    "ironing/ironing.yaml",
]

INTERESTING_INTS = ["-1", "0", "1", "2", "-5", "3", "7", "99", "65536", "2147483647",
                    "2147483648", "4294967296", "-2147483649", "9223372036854775807",
                    "18446744073709551616", "99999999999999999999999"]
INTERESTING_NUMBERS = ["nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "0", "-0", "1e400",
                       "0x10", "1.5.2", ""]
YAML_TOKENS = ["{", "}", "[", "]", ":", ": ", "- ", ",", "&a ", "*a", "*b", "!!binary ", "~",
               "\t", "'", "\"", "#", "? ", "|", ">", "<<: *a", "%YAML 1.2", "---", "...", "null",
               "true", "[[0, 0], [1]]", "{table: []}", "x", "-1", "1e400", "nan", ".inf"]
MSH_TOKENS = ["$Nodes", "$EndNodes", "$Elements", "$EndElements", "$Entities", "$EndEntities",
              "$PhysicalNames", "$EndPhysicalNames", "\"name\"", "-1", "0", "2147483648"]


def mutate_text(text, rng, tokens):
    """One to three line- or token-level mutations of a text file."""
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        if not lines:
            lines = [""]
        kind = rng.randrange(9)
        i = rng.randrange(len(lines))
        if kind == 0:  # delete a line
            del lines[i]
        elif kind == 1:  # duplicate a line
            lines.insert(i, lines[i])
        elif kind == 2:  # swap two lines
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif kind == 3:  # truncate (at a line or inside one)
            lines = lines[:i] + ([lines[i][: rng.randrange(len(lines[i]) + 1)]] if lines[i] else [])
        elif kind in (4, 5, 6):  # replace an integer / a number / a word
            matches = list(re.finditer(r"-?\d+(\.\d*)?([eE][-+]?\d+)?|[A-Za-z_]+", lines[i]))
            if matches:
                m = rng.choice(matches)
                pool = INTERESTING_INTS if kind == 4 else INTERESTING_NUMBERS if kind == 5 else (
                    tokens + INTERESTING_INTS)
                lines[i] = lines[i][: m.start()] + rng.choice(pool) + lines[i][m.end():]
        elif kind == 7:  # insert a token
            p = rng.randrange(len(lines[i]) + 1)
            lines[i] = lines[i][:p] + rng.choice(tokens) + lines[i][p:]
        else:  # replace the line by another one of the file
            lines[i] = rng.choice(lines)
    return "\n".join(lines)


def mutate_bytes(data, rng):
    """One to four byte-level mutations of a binary file."""
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        if not data:
            data = bytearray(b"\0")
        kind = rng.randrange(6)
        i = rng.randrange(len(data))
        if kind == 0:
            data[i] ^= 1 << rng.randrange(8)
        elif kind == 1:
            data[i] = rng.choice([0, 0xFF, 0x7F, 0x80])
        elif kind == 2:  # a 4-byte big-endian integer (netCDF's) with a boundary value
            value = rng.choice([0, 1, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 0x10000])
            data[i:i + 4] = value.to_bytes(4, "big")
        elif kind == 3:
            del data[rng.randrange(len(data) // 4, len(data)):]
        elif kind == 4:
            data[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 16)))
        else:
            del data[i:i + rng.randint(1, 64)]
    return bytes(data)


def limit_resources():
    # No address-space limit for sanitizer builds (--no-memory-limit): AddressSanitizer reserves
    # terabytes of virtual memory for its shadow and aborts under any RLIMIT_AS.
    if MEMORY_LIMIT > 0:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


class Runner:
    def __init__(self, mortise, timeout, save):
        self.mortise = mortise
        self.timeout = timeout
        self.save = save
        self.env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")

    def execute(self, command, directory, interruptible):
        """(exit code or -signal, output, outcome) with outcome 'ok', 'slow' or 'hang'."""
        with open(directory / "output.txt", "w+b") as out:
            process = subprocess.Popen([str(self.mortise)] + command, stdout=out,
                                       stderr=subprocess.STDOUT, cwd=directory, env=self.env,
                                       preexec_fn=limit_resources)
            outcome = "ok"
            try:
                process.wait(timeout=self.timeout)
            except subprocess.TimeoutExpired:
                if interruptible:  # a run may be long: it must stop cleanly on SIGINT
                    process.send_signal(signal.SIGINT)
                    try:
                        process.wait(timeout=10)
                        outcome = "slow"
                    except subprocess.TimeoutExpired:
                        outcome = "hang"
                else:
                    outcome = "hang"
                if outcome == "hang":
                    process.kill()
                    process.wait()
            out.seek(0)
            text = out.read().decode(errors="replace")
        return process.returncode, text, outcome

    def case(self, name, files, command, run):
        """Writes `files` ({name: bytes}) into a fresh directory and runs the program on them.
        Returns a failure description or None."""
        directory = Path(tempfile.mkdtemp(prefix="mortise_fuzz_"))
        try:
            for file_name, data in files.items():
                (directory / file_name).write_bytes(data)
            code, output, outcome = self.execute(command, directory, run)
            allowed = RUN_CODES | {INTERRUPTED} if run else CHECK_CODES
            failure = None
            if outcome == "hang":
                failure = f"hang (no exit within {self.timeout} s{' and 10 s after SIGINT' if run else ''})"
            elif code < 0:
                failure = f"killed by signal {-code} ({signal.Signals(-code).name})"
            elif code not in allowed:
                failure = f"exit code {code} (allowed: {sorted(allowed)})"
            elif code == INTERRUPTED and outcome != "slow":
                failure = "exit code 130 without an interrupt"
            summary = directory / "out" / "summary.json"
            if failure is None and run and summary.exists():
                try:
                    json.loads(summary.read_text())
                except ValueError as e:
                    failure = f"summary.json is not valid JSON: {e}"
            if failure and self.save:
                target = Path(self.save) / name
                target.mkdir(parents=True, exist_ok=True)
                for file_name, data in files.items():
                    (target / file_name).write_bytes(data)
                (target / "command.txt").write_text(" ".join(["mortise"] + command) + "\n")
                (target / "output.txt").write_text(output)
            return None if failure is None else f"{name}: mortise {' '.join(command)}: {failure}", code
        finally:
            shutil.rmtree(directory, ignore_errors=True)


def resolve_files(yaml_text, folder):
    """Makes the `file:` paths of an example absolute (the mutant lives elsewhere)."""
    return re.sub(r"(file:\s*)([^\s,}#]+)",
                  lambda m: m.group(1) + str((folder / m.group(2)).resolve()), yaml_text)


MSH_INPUT = """mesh:
  - name: cube
    file: mesh.msh
materials:
  m: {model: neo_hooke, E: 100, nu: 0.3}
bodies:
  cube: {blocks: [cube.solid], material: m}
boundary_conditions:
  - {set: cube.zmin, components: [x, y, z], value: 0}
  - {set: cube.origin, components: [x], value: 0}
loads:
  - {type: pressure, side_set: cube.zmax, value: 1}
steps: {end_time: 1.0, n_steps: 2}
output: {directory: out}
"""

BOX_INPUT = """mesh:
  - name: cube
    box: {min: [0, 0, 0], max: [1, 1, 1], divisions: [2, 2, 2], element: hex8}
materials:
  m: {model: neo_hooke, E: 100, nu: 0.3}
bodies:
  cube: {blocks: [cube.box], material: m}
boundary_conditions:
  - {set: cube.zmin, components: [x, y, z], value: 0}
loads:
  - {type: pressure, side_set: cube.zmax, value: 1}
steps: {end_time: 1.0, n_steps: 1}
output: {directory: out, exodus: true, vtu: false}
"""

EXODUS_INPUT = """mesh:
  - name: cube
    file: mesh.exo
materials:
  m: {model: neo_hooke, E: 100, nu: 0.3}
bodies:
  cube: {blocks: [cube.cube.box], material: m}
boundary_conditions:
  - {set: cube.cube.zmin, components: [x, y, z], value: 0}
loads:
  - {type: pressure, side_set: cube.cube.zmax, value: 1}
steps: {end_time: 1.0, n_steps: 1}
output: {directory: out}
"""


def exodus_seed(mortise):
    """An Exodus II mesh with blocks, node sets and side sets, written by mortise itself."""
    directory = Path(tempfile.mkdtemp(prefix="mortise_fuzz_seed_"))
    try:
        (directory / "box.yaml").write_text(BOX_INPUT)
        subprocess.run([str(mortise), "run", "-q", "box.yaml"], cwd=directory, check=True,
                       stdout=subprocess.DEVNULL)
        return (directory / "out" / "results.exo").read_bytes()
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def build_cases(args, rng):
    """(name, files, command, is_run) for every mutant, in a fixed order."""
    cases = []
    regressions = ROOT / "tests" / "data" / "fuzz_regressions"
    for path in sorted(regressions.glob("*")):
        if path.suffix == ".msh":
            cases.append((f"regression_{path.stem}", {"mesh.msh": path.read_bytes(),
                                                       "input.yaml": MSH_INPUT.encode()},
                          ["check", "input.yaml"], False))
        elif path.suffix == ".exo":
            cases.append((f"regression_{path.stem}", {"mesh.exo": path.read_bytes(),
                                                       "input.yaml": EXODUS_INPUT.encode()},
                          ["check", "input.yaml"], False))
        elif path.suffix == ".yaml":
            cases.append((f"regression_{path.stem}", {"input.yaml": path.read_bytes()},
                          ["check", "input.yaml"], False))
    n = args.count
    kinds = {k: v for k, v in (("yaml", n * 3 // 10), ("msh41", n * 3 // 10),
                               ("msh22", n * 2 // 10), ("exodus", n - n * 8 // 10))}
    seeds = [(ROOT / "examples" / s) for s in YAML_SEEDS]
    for i in range(kinds["yaml"]):
        seed = seeds[i % len(seeds)]
        text = resolve_files(seed.read_text(), seed.parent)
        mutant = mutate_text(text, rng, YAML_TOKENS)
        run = i % 5 == 0 and seed.name in ("cantilever.yaml", "uniaxial_tension_svk.yaml",
                                           "meshtying_patch_hex8.yaml", "contact_patch_hex8.yaml")
        command = ["run", "-q", "input.yaml", "-o", "out"] if run else ["check", "input.yaml"]
        cases.append((f"yaml_{i:04d}_{seed.stem}", {"input.yaml": mutant.encode()}, command, run))
    for kind, seed_name in (("msh41", "cube_41.msh"), ("msh22", "cube_22.msh")):
        text = (ROOT / "tests" / "data" / "gmsh" / seed_name).read_text()
        for i in range(kinds[kind]):
            mutant = mutate_text(text, rng, MSH_TOKENS)
            run = i % 8 == 0
            command = ["run", "-q", "input.yaml"] if run else ["check", "input.yaml"]
            cases.append((f"{kind}_{i:04d}", {"mesh.msh": mutant.encode(),
                                              "input.yaml": MSH_INPUT.encode()}, command, run))
    exo = exodus_seed(args.mortise)
    for i in range(kinds["exodus"]):
        mutant = mutate_bytes(exo, rng)
        cases.append((f"exodus_{i:04d}", {"mesh.exo": mutant, "input.yaml": EXODUS_INPUT.encode()},
                      ["check", "input.yaml"], False))
    return cases


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mortise", type=Path, default=ROOT / "build" / "release" / "bin" / "mortise")
    parser.add_argument("--seed", type=int, default=13)
    parser.add_argument("--count", type=int, default=300, help="mutants (split over the kinds)")
    parser.add_argument("--timeout", type=float, default=20, help="seconds per program call")
    parser.add_argument("--time-limit", type=float, default=60, help="seconds for everything")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--save", type=Path, help="folder for failing inputs")
    parser.add_argument("--no-memory-limit", action="store_true",
                        help="no address-space limit per call (sanitizer builds)")
    try:
        args = parser.parse_args()
    except SystemExit as e:
        sys.exit(0 if e.code == 0 else 64)
    if not os.access(args.mortise, os.X_OK):
        print(f"fuzz: {args.mortise} is not an executable", file=sys.stderr)
        sys.exit(64)
    if args.no_memory_limit:
        global MEMORY_LIMIT
        MEMORY_LIMIT = 0

    args.mortise = args.mortise.resolve()
    start = time.monotonic()
    rng = random.Random(args.seed)
    cases = build_cases(args, rng)
    runner = Runner(args.mortise.resolve(), args.timeout, args.save)
    failures, codes, done = [], {}, 0
    deadline = start + args.time_limit
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        pending = {}
        queue = list(cases)
        while queue or pending:
            while queue and len(pending) < args.jobs and time.monotonic() < deadline:
                name, files, command, run = queue.pop(0)
                pending[pool.submit(runner.case, name, files, command, run)] = name
            if not pending:
                break
            finished, _ = concurrent.futures.wait(pending, return_when="FIRST_COMPLETED")
            for future in finished:
                del pending[future]
                failure, code = future.result()
                done += 1
                codes[code] = codes.get(code, 0) + 1
                if failure:
                    failures.append(failure)
                    print(f"FAIL {failure}", flush=True)
    skipped = len(cases) - done
    elapsed = time.monotonic() - start
    by_code = ", ".join(f"{c}: {n}" for c, n in sorted(codes.items()))
    print(f"fuzz: seed {args.seed}, {done} of {len(cases)} inputs run in {elapsed:.1f} s "
          f"({skipped} skipped by the time limit); exit codes {by_code}; {len(failures)} failure(s)")
    for failure in failures:
        print(f"  {failure}")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
