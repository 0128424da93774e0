#!/usr/bin/python3
"""Prints what meshio reads from a Mortise result file, as JSON on stdout: the points, the point,
cell and field data (flattened, cell data concatenated over meshio's cell blocks), for
tests/integration/meshio_compat_test.cpp to compare with Mortise's own readers.

Usage: meshio_arrays.py FILE   (.vtu or .exo; Debian's python3-meshio, and python3-netcdf4 for
Exodus). Exits 1 with meshio's message when it cannot read the file."""
import json
import math
import sys

import meshio
import numpy as np


def flat(a):
    return [None if (isinstance(v, float) and math.isnan(v)) else v
            for v in np.asarray(a).ravel().tolist()]


def main():
    path = sys.argv[1]
    try:
        mesh = meshio.read(path)
    except Exception as e:  # noqa: BLE001 - the message is the point
        print(f"meshio cannot read {path}: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    out = {
        "points": flat(mesh.points),
        "point_data": {k: flat(v) for k, v in mesh.point_data.items()},
        "cell_data": {k: flat(np.concatenate([np.asarray(b).ravel() for b in v]))
                      for k, v in mesh.cell_data.items()},
        "field_data": {k: flat(v) for k, v in mesh.field_data.items()},
        "n_cells": int(sum(len(c.data) for c in mesh.cells)),
    }
    json.dump(out, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
