#!/usr/bin/env python3
"""Reads the fields of a `burstcoast run` output directory back with VTK and checks them.

Usage: read_vtk.py RUN_DIR

Opens RUN_DIR/fields.pvd with VTK's XML parser and every .vti it lists with
vtkXMLImageDataReader, and checks against RUN_DIR/summary.json: dimensions, origin, spacing,
array names and components of each part (part 0 the grid, part l its refined level l, with a
`refined` array on every level but the finest), the TimeValue of each snapshot against its collection time, a body
mask above 1/2 in the cell holding each body's centre at t = 0 and 0 in a domain corner, and
finite values everywhere.
Needs the `vtk` package from PyPI. Prints one line and exits 0 on success, 1 on a failed check.
"""

import json
import math
import sys
from pathlib import Path

from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.vtkIOXMLParser import vtkXMLDataParser


def fail(message):
    print(f"read_vtk: FAIL: {message}")
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def collection(path):
    """(time, part, file) triples of a .pvd collection, via VTK's XML parser."""
    parser = vtkXMLDataParser()
    parser.SetFileName(str(path))
    check(parser.Parse() == 1, f"{path}: VTK cannot parse it")
    root = parser.GetRootElement()
    check(root.GetName() == "VTKFile" and root.GetAttribute("type") == "Collection",
          f"{path}: not a VTK collection")
    sets = root.GetNestedElement(0)
    check(sets is not None and sets.GetName() == "Collection", f"{path}: no <Collection>")
    entries = [sets.GetNestedElement(i) for i in range(sets.GetNumberOfNestedElements())]
    return [(float(e.GetAttribute("timestep")), int(e.GetAttribute("part") or 0),
             e.GetAttribute("file")) for e in entries]


def cell_index(image, x):
    """Flat cell index of the cell containing point x (2 or 3 coordinates)."""
    dims = [max(n - 1, 1) for n in image.GetDimensions()]
    origin, spacing = image.GetOrigin(), image.GetSpacing()
    ijk = [min(max(int((x[d] - origin[d]) / spacing[d]), 0), dims[d] - 1) if d < len(x) else 0
           for d in range(3)]
    return ijk[0] + dims[0] * (ijk[1] + dims[1] * ijk[2])


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    run = Path(sys.argv[1])
    summary = json.loads((run / "summary.json").read_text())
    dim = summary["dimension"]
    levels = [summary["grid"]] + summary.get("refined_levels", [])
    snapshots = collection(run / "fields.pvd")
    check(len(snapshots) == summary["files"]["snapshots"] and snapshots,
          f"{len(snapshots)} snapshots listed, summary says {summary['files']['snapshots']}")
    for part in range(len(levels)):
        times = [t for t, p, _ in snapshots if p == part]
        check(times and all(a < b for a, b in zip(times, times[1:])),
              f"part {part}: times not increasing")
    check(all(0 <= p < len(levels) for _, p, _ in snapshots), "a part without a level")
    for time, part, file in snapshots:
        grid = levels[part]
        cells = grid["cells"] + [1] * (3 - dim)
        expected = {"velocity": 3, "pressure": 1, "vorticity": 1 if dim == 2 else 3,
                    "body_mask": 1, "q_criterion": 1}
        if part + 1 < len(levels):
            expected["refined"] = 1
        reader = vtkXMLImageDataReader()
        reader.SetFileName(str(run / file))
        reader.Update()
        image = reader.GetOutput()
        want_dims = tuple(n + 1 if d < dim else 1 for d, n in enumerate(cells))
        check(image.GetDimensions() == want_dims,
              f"{file}: dimensions {image.GetDimensions()}, expected {want_dims}")
        check(image.GetNumberOfCells() == math.prod(cells), f"{file}: cell count")
        h = grid["cell_size_m"]
        check(all(abs(s - h) <= 1e-12 * h for s in image.GetSpacing()), f"{file}: spacing")
        origin = grid["origin_m"] + [0.0] * (3 - dim)
        check(all(abs(a - b) <= 1e-12 for a, b in zip(image.GetOrigin(), origin)), f"{file}: origin")
        data = image.GetCellData()
        names = {data.GetArrayName(i): data.GetArray(i).GetNumberOfComponents()
                 for i in range(data.GetNumberOfArrays())}
        check(names == expected, f"{file}: arrays {names}, expected {expected}")
        for name in names:
            array = data.GetArray(name)
            check(array.GetNumberOfTuples() == math.prod(cells), f"{file}: {name} length")
            for c in range(array.GetNumberOfComponents()):
                lo, hi = array.GetRange(c)
                check(math.isfinite(lo) and math.isfinite(hi), f"{file}: {name} not finite")
        stamp = image.GetFieldData().GetArray("TimeValue").GetValue(0)
        check(abs(stamp - time) <= 1e-12 * max(1.0, abs(time)), f"{file}: TimeValue {stamp} vs {time}")
        mask = data.GetArray("body_mask")
        lo, hi = mask.GetRange()
        check(0.0 <= lo and hi <= 1.0, f"{file}: body_mask outside [0, 1]")
        check(mask.GetValue(0) == 0.0, f"{file}: body_mask {mask.GetValue(0)} in a corner")
        for body in summary["bodies"]:
            if summary["steps"] == 0 or time == 0.0:
                value = mask.GetValue(cell_index(image, body["centre_m"]))
                check(value > 0.5, f"{file}: body_mask {value} at a body's centre")
    total = sum(math.prod(level["cells"]) for level in levels)
    print(f"read_vtk: OK: {len(snapshots)} snapshots, {len(levels)} levels, {total} cells, "
          f"arrays {sorted(names)}")


if __name__ == "__main__":
    main()
