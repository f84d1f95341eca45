"""Times ParaView's Projected Tetra volume rendering of one unstructured grid (run with pvbatch).

    PYTHONPATH=bench/.paraview/root/usr/lib/python3/dist-packages \
    xvfb-run -a pvbatch bench/paraview_volume.py FILE FIELD WIDTH HEIGHT CAMERA TF_JSON UNIT_DISTANCE FRAMES \
        [--screenshot OUT.png] [--json OUT.json] [--mapper 'Projected tetra']

CAMERA is shellmarch's ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy (eye, focal point, view up, vertical view angle
in degrees), or 'auto' for shellmarch's default view of the bounds. TF_JSON is a ParaView colour-map
file ([{"RGBPoints": [...], "Points": [...]}]); its colours are interpolated in RGB space, as
shellmarch does. UNIT_DISTANCE is ScalarOpacityUnitDistance, in world units.

It loads the file (timed: load_ms), shows FIELD as a Volume with the 'Projected tetra' mapper (which
tetrahedralizes non-tetrahedral cells itself), renders once (first_ms: data delivery,
tetrahedralization, mapper set-up and one frame), then FRAMES more (frames_ms). The camera is marked
modified before each timed frame so that every frame re-sorts the cells, and each timing waits for
the OpenGL commands to finish (glFinish) before it stops. Prints one line of JSON.
"""
import argparse
import json
import math
import statistics
import sys
import time

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, GetOpacityTransferFunction,
                             Render, SaveScreenshot, Show, XMLUnstructuredGridReader)
import paraview.simple


def parse_camera(text):
    parts = text.split(":")
    if len(parts) != 4:
        raise SystemExit("camera: expected ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy, got %r" % text)
    eye, look, up = ([float(v) for v in p.split(",")] for p in parts[:3])
    return eye, look, up, float(parts[3])


def default_camera(bounds):
    """shellmarch's default_view: fovy 30, the bounding sphere fills the view, from (0.6, 0.35, 1)."""
    lo, hi = bounds[0::2], bounds[1::2]
    centre = [0.5 * (a + b) for a, b in zip(lo, hi)]
    radius = 0.5 * math.sqrt(sum((b - a) ** 2 for a, b in zip(lo, hi)))
    fovy = 30.0
    distance = radius / math.sin(math.radians(fovy) * 0.5)
    d = [0.6, 0.35, 1.0]
    n = math.sqrt(sum(v * v for v in d))
    eye = [c + distance * v / n for c, v in zip(centre, d)]
    return eye, centre, [0.0, 1.0, 0.0], fovy


def mapper_name(rep):
    v = rep.SelectMapper  # a StringListProperty in 5.11
    return v if isinstance(v, str) else str(v[0]) if len(v) else ""


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("field")
    ap.add_argument("width", type=int)
    ap.add_argument("height", type=int)
    ap.add_argument("camera")
    ap.add_argument("tf")
    ap.add_argument("unit_distance", type=float)
    ap.add_argument("frames", type=int)
    ap.add_argument("--screenshot", default="")
    ap.add_argument("--json", default="")
    ap.add_argument("--mapper", default="Projected tetra",
                    help="SelectMapper: 'Projected tetra', 'Z sweep', 'Bunyk ray cast' or 'Resample To Image'")
    a = ap.parse_args(argv)

    # Render() resets the camera on the first call of a session: keep the camera that is set here.
    paraview.simple._funcs_internals.first_render = False

    t0 = time.perf_counter()
    reader = XMLUnstructuredGridReader(FileName=[a.file])
    reader.UpdatePipeline()
    load_ms = (time.perf_counter() - t0) * 1e3
    info = reader.GetDataInformation()
    bounds = list(info.GetBounds())
    cells = info.GetNumberOfCells()

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [a.width, a.height]
    view.OrientationAxesVisibility = 0
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    if hasattr(view, "UseFXAA"):
        view.UseFXAA = 0

    rep = Show(reader, view)
    rep.SetRepresentationType("Volume")
    rep.SelectMapper = a.mapper
    association = "POINTS"
    if a.field not in reader.PointData.keys():
        if a.field in reader.CellData.keys():
            association = "CELLS"
        else:
            raise SystemExit("%s: no point or cell field %r (points: %s, cells: %s)" %
                             (a.file, a.field, reader.PointData.keys(), reader.CellData.keys()))
    ColorBy(rep, (association, a.field))

    with open(a.tf) as f:
        tf = json.load(f)
    if isinstance(tf, list):
        tf = tf[0]
    lut = GetColorTransferFunction(a.field)
    pwf = GetOpacityTransferFunction(a.field)
    lut.AutomaticRescaleRangeMode = "Never"
    pwf.AllowDuplicateScalars = 1
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [float(v) for v in tf["RGBPoints"]]
    pwf.Points = [float(v) for v in tf["Points"]]
    lut.ScalarRangeInitialized = 1.0
    rep.LookupTable = lut
    rep.ScalarOpacityFunction = pwf
    rep.ScalarOpacityUnitDistance = a.unit_distance
    if "Shade" in rep.ListProperties():
        rep.Shade = 0

    eye, look, up, fovy = default_camera(bounds) if a.camera == "auto" else parse_camera(a.camera)
    view.CameraPosition = eye
    view.CameraFocalPoint = look
    view.CameraViewUp = up
    view.CameraViewAngle = fovy
    view.CameraParallelProjection = 0

    window = view.GetRenderWindow()

    def frame():
        t = time.perf_counter()
        Render(view)
        window.WaitForCompletion()  # glFinish: llvmpipe may still be drawing when Render returns
        return (time.perf_counter() - t) * 1e3

    first_ms = frame()
    camera = view.GetActiveCamera()
    frames_ms = []
    for _ in range(a.frames):
        camera.Modified()  # same view, but the mapper sees a new camera and sorts again
        frames_ms.append(frame())

    if a.screenshot:
        SaveScreenshot(a.screenshot, view, ImageResolution=[a.width, a.height], TransparentBackground=0)

    gl_renderer = gl_version = ""
    for line in window.ReportCapabilities().splitlines():
        if "renderer string" in line:
            gl_renderer = line.split(":", 1)[1].strip()
        if "version string" in line and not gl_version:
            gl_version = line.split(":", 1)[1].strip()
    result = {
        "file": a.file,
        "field": a.field,
        "cells": cells,
        "bounds": bounds,
        "size": [a.width, a.height],
        "camera": "%s:%s:%s:%g" % (",".join("%.9g" % v for v in eye), ",".join("%.9g" % v for v in look),
                                   ",".join("%.9g" % v for v in up), fovy),
        "mapper": mapper_name(rep),
        "gl_renderer": gl_renderer,
        "gl_version": gl_version,
        "unit_distance": a.unit_distance,
        "load_ms": load_ms,
        "first_ms": first_ms,
        "frames_ms": frames_ms,
        "frame_ms_median": statistics.median(frames_ms) if frames_ms else None,
        "screenshot": a.screenshot,
    }
    text = json.dumps(result)
    if a.json:
        with open(a.json, "w") as f:
            f.write(text + "\n")
    print(text)
    sys.stdout.flush()


main(sys.argv[1:])
