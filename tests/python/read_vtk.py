#!/usr/bin/env python3
"""Outside-reader check of bolus's ParaView output with VTK's own readers (`pip install vtk`).

Usage: read_vtk.py FILE [--expect-levels N] [--expect-blocks N] [--expect-blanked N]
                   [--expect-points N] [--expect-lines N]

FILE is a `.pvd` (every step and part is checked), a `.vthb`, a `.vti` or a `.vtp`. A `.vtp`
(an IB run's structure) is read with vtkXMLPolyDataReader: points (must be Float64), lines,
the range of every point and cell array. A `.vthb` is read with
vtkXMLUniformGridAMRReader (all levels), which also blanks coarse cells covered by finer ones,
and each patch it references is read again on its own with vtkXMLImageDataReader and compared
with the index (extent vs amr_box, spacing). Prints levels, blocks, cells, blanked cells and the
range of every cell array; exits non-zero on any VTK error or failed expectation.
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes
from vtkmodules.vtkIOXML import (
    vtkXMLImageDataReader,
    vtkXMLPolyDataReader,
    vtkXMLUniformGridAMRReader,
)

LOG = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(LOG)
BLANK = vtkDataSetAttributes.HIDDENCELL | vtkDataSetAttributes.REFINEDCELL


class Failure(Exception):
    pass


_seen = [0]


def check_log(what):
    full = LOG.GetOutput() or ""
    text, _seen[0] = full[_seen[0]:], len(full)
    if "ERROR" in text:
        raise Failure(f"VTK reported errors reading {what}:\n{text}")


def ranges(datasets, point=False):
    """Per cell (or point) array: (min, max) over all given datasets (vectors: magnitude)."""
    out = {}
    for ds in datasets:
        cd = ds.GetPointData() if point else ds.GetCellData()
        for i in range(cd.GetNumberOfArrays()):
            a = cd.GetArray(i)
            if a is None or a.GetName() == "vtkGhostType":
                continue
            comp = -1 if a.GetNumberOfComponents() > 1 else 0
            lo, hi = a.GetRange(comp)
            old = out.get(a.GetName())
            out[a.GetName()] = (lo, hi) if old is None else (min(old[0], lo), max(old[1], hi))
    return out


def read_vti(path):
    r = vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    check_log(path)
    img = r.GetOutput()
    if img is None or img.GetNumberOfCells() == 0:
        raise Failure(f"{path}: no cells")
    return img


def read_vtp(path, args):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    check_log(path)
    pd = r.GetOutput()
    n, lines = pd.GetNumberOfPoints(), pd.GetNumberOfLines()
    if n == 0:
        raise Failure(f"{path}: no points")
    if pd.GetPoints().GetDataType() != 11:  # VTK_DOUBLE
        raise Failure(f"{path}: points are not Float64")
    print(f"{os.path.basename(path)}: points={n} lines={lines} bounds={pd.GetBounds()}")
    for kind, point in (("point", True), ("cell", False)):
        for name, (lo, hi) in sorted(ranges([pd], point).items()):
            print(f"  {kind} {name}: [{lo:.6g}, {hi:.6g}]")
    if args.expect_points is not None and n != args.expect_points:
        raise Failure(f"{path}: {n} points, expected {args.expect_points}")
    if args.expect_lines is not None and lines != args.expect_lines:
        raise Failure(f"{path}: {lines} lines, expected {args.expect_lines}")


def read_vthb(path, args):
    r = vtkXMLUniformGridAMRReader()
    r.SetFileName(path)
    r.SetMaximumLevelsToReadByDefault(0)  # 0 = all levels
    r.Update()
    check_log(path)
    amr = r.GetOutput()
    nlev = amr.GetNumberOfLevels()
    blocks, cells, blanked, datasets = [], [], 0, []
    for l in range(nlev):
        nb = amr.GetNumberOfBlocks(l) if hasattr(amr, "GetNumberOfBlocks") else amr.GetNumberOfDataSets(l)
        blocks.append(nb)
        c = 0
        for b in range(nb):
            get = getattr(amr, "GetDataSetAsImageData", amr.GetDataSet)
            ds = get(l, b)
            if ds is None:
                raise Failure(f"{path}: level {l} block {b} not loaded")
            c += ds.GetNumberOfCells()
            ghost = ds.GetCellData().GetArray("vtkGhostType")
            if ghost is not None:
                blanked += int(((vtk_to_numpy(ghost) & BLANK) != 0).sum())
            datasets.append(ds)
        cells.append(c)
    if hasattr(amr, "CheckValidity") and not amr.CheckValidity():
        raise Failure(f"{path}: vtkOverlappingAMR.CheckValidity() failed")

    # Every referenced patch on its own, against the index.
    base = os.path.dirname(path)
    root = ET.parse(path).getroot()
    origin = [float(v) for v in root.find("vtkOverlappingAMR").get("origin").split()]
    for blk in root.iter("Block"):
        spacing = [float(v) for v in blk.get("spacing").split()]
        for d in blk.iter("DataSet"):
            box = [int(v) for v in d.get("amr_box").split()]
            img = read_vti(os.path.join(base, d.get("file")))
            ext = img.GetExtent()
            want = (box[0], box[1] + 1, box[2], box[3] + 1, box[4], box[5] + 1)
            if tuple(ext) != want:
                raise Failure(f"{d.get('file')}: extent {ext} != amr_box {box} + 1")
            if any(abs(a - b) > 1e-12 * abs(b) for a, b in zip(img.GetSpacing(), spacing)):
                raise Failure(f"{d.get('file')}: spacing {img.GetSpacing()} != {spacing}")
            if tuple(img.GetOrigin()) != tuple(origin):
                raise Failure(f"{d.get('file')}: origin {img.GetOrigin()} != {origin}")

    total = sum(cells)
    bs = [ds.GetBounds() for ds in datasets]
    bounds = [f(b[i] for b in bs) for i in range(6) for f in [(min, max)[i % 2]]]
    print(f"{os.path.basename(path)}: levels={nlev} blocks={blocks} cells={cells} "
          f"blanked={blanked} visible={total - blanked} bounds={tuple(round(b, 12) for b in bounds)}")
    for name, (lo, hi) in sorted(ranges(datasets).items()):
        print(f"  {name}: [{lo:.6g}, {hi:.6g}]")
    if nlev == 0 or total == 0:
        raise Failure(f"{path}: empty AMR data set")
    if args.expect_levels is not None and nlev != args.expect_levels:
        raise Failure(f"{path}: {nlev} levels, expected {args.expect_levels}")
    if args.expect_blocks is not None and sum(blocks) != args.expect_blocks:
        raise Failure(f"{path}: {sum(blocks)} blocks, expected {args.expect_blocks}")
    if args.expect_blanked is not None and blanked != args.expect_blanked:
        raise Failure(f"{path}: {blanked} blanked cells, expected {args.expect_blanked}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("--expect-levels", type=int)
    ap.add_argument("--expect-blocks", type=int, help="total blocks over all levels")
    ap.add_argument("--expect-blanked", type=int, help="coarse cells hidden by finer levels")
    ap.add_argument("--expect-points", type=int, help="points of every .vtp")
    ap.add_argument("--expect-lines", type=int, help="lines of every .vtp")
    args = ap.parse_args()
    path = args.file
    try:
        if path.endswith(".pvd"):
            root = ET.parse(path).getroot()
            steps = list(root.iter("DataSet"))
            if not steps:
                raise Failure(f"{path}: no DataSet entries")
            for s in steps:
                f = os.path.join(os.path.dirname(path), s.get("file"))
                print(f"timestep {s.get('timestep')} part {s.get('part')}:", end=" ")
                if f.endswith(".vtp"):
                    read_vtp(f, args)
                else:
                    read_vthb(f, args)
        elif path.endswith(".vtp"):
            read_vtp(path, args)
        elif path.endswith(".vthb"):
            read_vthb(path, args)
        elif path.endswith(".vti"):
            img = read_vti(path)
            print(f"{os.path.basename(path)}: cells={img.GetNumberOfCells()} "
                  f"extent={img.GetExtent()} origin={img.GetOrigin()} spacing={img.GetSpacing()}")
            for name, (lo, hi) in sorted(ranges([img]).items()):
                print(f"  {name}: [{lo:.6g}, {hi:.6g}]")
        else:
            raise Failure(f"{path}: expected .pvd, .vthb, .vti or .vtp")
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
