#!/usr/bin/python3
"""Face-to-face contact: the default formulation (`auto`) against classical mortar (issue 25).

A punch 1 x 1 x 0.5 (the slave, its bottom face) pressed 0.02 into a block 2 x 2 x 1 (the
master, its top face) by its top face, which is held laterally; Neo-Hooke, nu = 0.3 in both,
E_punch = 10, E_block = ratio x 10; two load steps. Every combination of

    element       hex8, hex20
    mesh size     level 1, 2, 3 (slave cells across the punch: 3L for hex8, 2L for hex20)
    ratio         E_block / E_punch = 1, 1e2, 1e5
    slave         finer than the master (master h about 1.5 x slave h; 1.33-1.6 x for hex20,
                  rounded to whole cells) or coarser (master h = 0.67 x slave h)

is run with `formulation: auto` (the default), `mortar`, and, for comparison, an explicit
`point_line_surface` (what `auto` chose for these inputs before issue 25). Measured from each
run's last step: summary.json `interfaces[0].max_penetration` (every slave node's signed
distance to the master surface along the master's normal field, positive inside), the active
nodes, and the pressure error

    e_p = sqrt(mean_k (p_k - p_ref(X_k))^2) / p_mean_ref

over all slave nodes k: p_k the node's `contact_pressure` (interface VTU), p_ref the pressure of
a fine mortar run (hex8, 18 cells across the punch, same ratio) interpolated bilinearly at the
node's reference position X_k, p_mean_ref the reference's total force over the punch area. The
point_line_surface column's p_k is its surface part only (`contact_pressure`; line loads and
point forces are reported separately by the program).

The edge-on-elastic-plate case is examples/edge_contact (hex8 and hex20) without the plate's
fixed top (the plate held at its bottom only), run with the default and with mortar.

Prints markdown tables (docs/verification.md, "Face-to-face contact: the default against
mortar") and exits 1 if a face-to-face case misses ratio <= 1.5 in penetration or pressure error.

    /usr/bin/python3 scripts/face_contact_study.py [--out DIR] [--levels 1 2 3] [--jobs N]
"""
import argparse
import base64
import concurrent.futures
import json
import math
import re
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "build/release/bin/mortise"
E_PUNCH = 10.0
PRESS = 0.02  # the punch top's prescribed downward displacement
LIMIT = 1.5  # the requirement: default within 1.5 x mortar


# --- reading results --------------------------------------------------------------------------

def read_vtu(path):
    """Point arrays of a VTU written by Mortise (binary, uncompressed, UInt64 headers)."""
    text = Path(path).read_text()
    if "compressor=" in text:
        raise RuntimeError(f"{path}: compressed VTU not supported")
    out = {}
    types = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1",
             "Int8": "i1", "UInt64": "<u8"}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)"([^>]*)>\s*(\S+)\s*</DataArray>',
                         text):
        kind, name, attributes, data = m.groups()
        n_bytes = struct.unpack("<Q", base64.b64decode(data[:12]))[0]
        values = np.frombuffer(base64.b64decode(data[12:])[:n_bytes], dtype=types[kind])
        components = re.search(r'NumberOfComponents="(\d+)"', attributes)
        if components and int(components.group(1)) > 1:
            values = values.reshape(-1, int(components.group(1)))
        out[name] = values
    return out


def last_interface_vtu(out_dir):
    files = sorted(Path(out_dir).glob("interface_*_*.vtu"))
    return files[-1] if files else None


def run(name, text, out_root):
    """Runs one input (written to out_root/name.yaml); returns what the tables need."""
    out_root.mkdir(parents=True, exist_ok=True)
    path = out_root / f"{name}.yaml"
    path.write_text(text)
    out = out_root / name
    proc = subprocess.run([str(BIN), "run", str(path), "-q", "-o", str(out)], capture_output=True,
                          text=True)
    result = {"name": name, "exit": proc.returncode}
    summary_path = out / "summary.json"
    if not summary_path.exists():
        result["status"] = f"no summary (exit {proc.returncode}): {proc.stderr.strip()[-200:]}"
        return result
    summary = json.loads(summary_path.read_text())
    result["status"] = summary["status"]
    result["failure"] = summary.get("failure", "")
    steps = summary["steps"]
    if not steps:
        return result
    last = steps[-1]
    result["time"] = last["time"]
    interface = next(i for i in last["interfaces"] if "active_nodes" in i)
    result.update({k: interface[k] for k in
                   ("formulation", "active_nodes", "slave_nodes", "max_penetration",
                    "line_traction_min", "line_traction_max", "surface_nodes", "line_nodes",
                    "point_nodes")})
    result["force"] = interface["slave_contact_force"][2]
    vtu = last_interface_vtu(out)
    if vtu is not None:
        d = read_vtu(vtu)
        result["points"] = d["Points"].reshape(-1, 3)
        result["pressure"] = d["contact_pressure"]
        result["line_traction"] = d["line_traction"]
        result["contact_force"] = d["contact_force"]
        result["status_field"] = d["contact_status"]
        result["displacement"] = d["displacement"]
    return result


# --- the inputs -------------------------------------------------------------------------------

def punch_input(element, slave_cells, master_cells, ratio, formulation, punch_z=None,
                block_z=None, slave="punch.zmin"):
    punch_z = punch_z or max(2, slave_cells * 2 // 3)
    block_z = block_z or max(2, master_cells // 2)
    return f"""title: "face contact study: punch {slave_cells} on block {master_cells}, {element}, ratio {ratio:g}"
mesh:
  - name: block
    box: {{min: [0, 0, 0], max: [2, 2, 1], divisions: [{master_cells}, {master_cells}, {block_z}], element: {element}}}
  - name: punch
    box: {{min: [0.5, 0.5, 1], max: [1.5, 1.5, 1.5], divisions: [{slave_cells}, {slave_cells}, {punch_z}], element: {element}}}
materials:
  block: {{model: neo_hooke, E: {E_PUNCH * ratio:.6g}, nu: 0.3}}
  punch: {{model: neo_hooke, E: {E_PUNCH:.6g}, nu: 0.3}}
bodies:
  block: {{blocks: [block.box], material: block}}
  punch: {{blocks: [punch.box], material: punch}}
boundary_conditions:
  - {{set: block.zmin, components: [x, y, z], value: 0}}
  - {{set: punch.zmax, components: [x, y], value: 0}}
  - {{set: punch.zmax, components: [z], value: -{PRESS}}}
interfaces:
  - {{name: contact, type: contact, slave: {slave}, master: block.zmax, formulation: {formulation}}}
steps: {{end_time: 1.0, n_steps: 2}}
solver:
  # The stiff block's internal forces (E up to 1e6) have a round-off floor of about 3e-16 E.
  newton: {{residual_abs: {max(1e-10, 1e-13 * E_PUNCH * ratio):.3g}}}
"""


def edge_input(hex20, formulation):
    source = ROOT / "examples/edge_contact" / ("edge_contact_hex20.yaml" if hex20 else
                                              "edge_contact.yaml")
    lines = []
    for line in source.read_text().splitlines():
        if "set: plate.zmax" in line:
            continue  # the plate is elastic: only its bottom is held
        lines.append(line.replace("formulation: point_line_surface", f"formulation: {formulation}"))
    return "\n".join(lines) + "\n"


# Slave cells across the punch and master cells across the block (twice as wide) per level.
def meshes(element, level):
    n = 3 * level if element == "hex8" else 2 * level
    # master h = 2 / m: finer slave -> m = 4n/3 (h_m = 1.5 h_s); coarser slave -> m = 3n
    # (h_m = 0.67 h_s).
    return {"finer": (n, round(4 * n / 3)), "coarser": (n, 3 * n)}


# --- the measures -----------------------------------------------------------------------------

class Reference:
    """Bilinear interpolation of a fine hex8 mortar run's nodal pressure over the punch face."""

    def __init__(self, result, cells):
        x = result["points"]
        self.ticks = np.linspace(0.5, 1.5, cells + 1)
        self.grid = np.full((cells + 1, cells + 1), np.nan)
        i = np.rint((x[:, 0] - 0.5) * cells).astype(int)
        j = np.rint((x[:, 1] - 0.5) * cells).astype(int)
        self.grid[i, j] = result["pressure"]
        assert not np.isnan(self.grid).any()
        self.mean = result["force"] / 1.0  # punch area 1
        self.force = result["force"]

    def __call__(self, X):
        n = len(self.ticks) - 1
        u = np.clip((X[:, 0] - 0.5) * n, 0, n - 1e-12)
        v = np.clip((X[:, 1] - 0.5) * n, 0, n - 1e-12)
        i, j = np.floor(u).astype(int), np.floor(v).astype(int)
        a, b = u - i, v - j
        g = self.grid
        return ((1 - a) * (1 - b) * g[i, j] + a * (1 - b) * g[i + 1, j] + (1 - a) * b * g[i, j + 1] +
                a * b * g[i + 1, j + 1])


def pressure_error(result, reference):
    if "pressure" not in result:
        return math.nan
    p = np.asarray(result["pressure"], dtype=float)
    ref = reference(result["points"])
    return float(np.sqrt(np.mean((p - ref) ** 2)) / reference.mean)


FLOOR = 1e-12 * PRESS  # penetrations below this are round-off


def ratio(a, b, floor=0.0):
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.nan
    if a <= floor and b <= floor:
        return 1.0
    if b <= floor:
        return math.inf
    return a / b


def fmt(x, digits=2):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if isinstance(x, float) and math.isinf(x):
        return "∞"
    return f"{x:.{digits}e}" if isinstance(x, float) else str(x)


def converged(r):
    return r.get("status") == "ok"


# --- main -------------------------------------------------------------------------------------

def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results/face_contact_study")
    parser.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--ratios", type=float, nargs="+", default=[1.0, 1e2, 1e5])
    parser.add_argument("--elements", nargs="+", default=["hex8", "hex20"])
    parser.add_argument("--reference-cells", type=int, default=18)
    parser.add_argument("--no-edge", action="store_true", help="skip the edge-on-plate case")
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time")
    args = parser.parse_args()
    if not BIN.exists():
        sys.exit(f"build first: {BIN} is missing")

    jobs = {}  # name -> yaml text
    for r in args.ratios:
        n = args.reference_cells
        jobs[f"reference_r{r:g}"] = punch_input("hex8", n, 2 * n, r, "mortar", punch_z=n // 2,
                                                block_z=n // 2)
    cases = []
    for element in args.elements:
        for level in args.levels:
            for r in args.ratios:
                for side, (ns, nm) in meshes(element, level).items():
                    case = f"{element}_L{level}_r{r:g}_{side}"
                    cases.append((case, element, level, r, side, ns, nm))
                    for f in ("auto", "mortar", "point_line_surface"):
                        jobs[f"{case}_{f}"] = punch_input(element, ns, nm, r, f)
    # The issue's two inputs (E_block = 1e5, E_punch = 10: ratio 1e4).
    # The last: the whole punch surface but its top as the slave side (the vertical edges stay
    # feature edges: auto is point_line_surface with the bottom's nodes as surface nodes).
    whole = "[punch.zmin, punch.xmin, punch.xmax, punch.ymin, punch.ymax]"
    issue = [("issue_punch_3x3x2", 3, 6, 2, 2, "punch.zmin"),
             ("issue_punch_6x6x4", 6, 6, 4, 2, "punch.zmin"),
             ("issue_punch_3x3x2_whole_punch_slave", 3, 6, 2, 2, whole)]
    for name, ns, nm, pz, bz, slave in issue:
        for f in ("auto", "mortar", "point_line_surface"):
            jobs[f"{name}_{f}"] = punch_input("hex8", ns, nm, 1e4, f, punch_z=pz, block_z=bz,
                                              slave=slave)
    if not args.no_edge:
        for hex20 in (False, True):
            for f in ("auto", "mortar"):
                jobs[f"edge_plate{'_hex20' if hex20 else ''}_{f}"] = edge_input(hex20, f)

    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run, name, text, args.out): name for name, text in jobs.items()}
        for future in concurrent.futures.as_completed(futures):
            r = future.result()
            results[r["name"]] = r
            print(f"  {r['name']}: {r.get('status')} {r.get('formulation', '')} "
                  f"pen {fmt(r.get('max_penetration', math.nan))}", file=sys.stderr)

    references = {}
    for r in args.ratios:
        ref = results[f"reference_r{r:g}"]
        if not converged(ref):
            sys.exit(f"reference run for ratio {r:g} failed: {ref.get('failure', ref['status'])}")
        references[r] = Reference(ref, args.reference_cells)
    references[1e4] = None

    misses = []
    print("| element | level | E_block/E_punch | slave | slave × master cells | auto chose | "
          "active (auto / mortar / pls) | penetration auto | mortar | ratio | pls | "
          "e_p auto | mortar | ratio | pls |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for case, element, level, r, side, ns, nm in cases:
        a, m, p = (results[f"{case}_{f}"] for f in ("auto", "mortar", "point_line_surface"))
        row = [element, str(level), f"{r:g}", side, f"{ns}² × {nm}²"]
        if not (converged(a) and converged(m)):
            misses.append(f"{case}: auto {a.get('status')}, mortar {m.get('status')}")
            row += [a.get("formulation", "–"), "–", a.get("status"), m.get("status")] + ["–"] * 8
            print("| " + " | ".join(row) + " |")
            continue
        ref = references[r]
        pen = [x.get("max_penetration", math.nan) if converged(x) else math.nan
               for x in (a, m, p)]
        err = [pressure_error(x, ref) if converged(x) else math.nan for x in (a, m, p)]
        rp, re_ = ratio(pen[0], pen[1], FLOOR), ratio(err[0], err[1])
        if not (rp <= LIMIT and re_ <= LIMIT):
            misses.append(f"{case}: penetration ratio {rp:.3g}, pressure error ratio {re_:.3g}")
        active = " / ".join(f"{x['active_nodes']}" if converged(x) else x.get("status", "?")
                            for x in (a, m, p)) + f" of {a['slave_nodes']}"
        row += [a["formulation"], active, fmt(pen[0]), fmt(pen[1]), f"{rp:.3f}", fmt(pen[2]),
                fmt(err[0]), fmt(err[1]), f"{re_:.3f}", fmt(err[2])]
        print("| " + " | ".join(row) + " |")

    print()
    print("The issue's inputs (hex8, E_block = 1e5, E_punch = 10; no pressure reference):")
    print()
    print("| input | auto chose | active (auto / mortar / pls) | penetration auto | mortar | "
          "ratio | pls |")
    print("|---|---|---|---|---|---|---|")
    for name, *_ in issue:
        a, m, p = (results[f"{name}_{f}"] for f in ("auto", "mortar", "point_line_surface"))
        pen = [x.get("max_penetration", math.nan) for x in (a, m, p)]
        rp = ratio(pen[0], pen[1], FLOOR)
        if not rp <= LIMIT:
            misses.append(f"{name}: penetration ratio {rp:.3g}")
        active = " / ".join(str(x.get("active_nodes", x.get("status"))) for x in (a, m, p))
        print(f"| {name} | {a.get('formulation')} | {active} of {a.get('slave_nodes')} | "
              f"{fmt(pen[0])} | {fmt(pen[1])} | {rp:.3f} | {fmt(pen[2])} |")

    if not args.no_edge:
        print()
        print("Edge on an elastic plate (examples/edge_contact without the plate's fixed top):")
        print()
        print("| input | formulation | status | reached t | active | max node penetration | "
              "F_z | edge load min … max (spread) |")
        print("|---|---|---|---|---|---|---|---|")
        for hex20 in (False, True):
            for f in ("auto", "mortar"):
                x = results[f"edge_plate{'_hex20' if hex20 else ''}_{f}"]
                spread = "–"
                if x.get("line_traction_min") is not None:
                    lo, hi = x["line_traction_min"], x["line_traction_max"]
                    spread = f"{lo:.6g} … {hi:.6g} ({(hi - lo) / hi:.2g})"
                status = x.get("status")
                if status != "ok":
                    status += f": {x.get('failure', '')[:70]}"
                print(f"| edge_contact{'_hex20' if hex20 else ''} | {x.get('formulation', f)} | "
                      f"{status} | {x.get('time', 0):.4g} | {x.get('active_nodes', '–')} | "
                      f"{fmt(x.get('max_penetration', math.nan))} | "
                      f"{x.get('force', math.nan):.6g} | {spread} |")

    print()
    if misses:
        print(f"**{len(misses)} face-to-face case(s) miss ratio ≤ {LIMIT}:**")
        for m in misses:
            print(f"- {m}")
        return 1
    print(f"Every face-to-face case: default within {LIMIT} × mortar in nodal penetration and "
          "pressure error.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
