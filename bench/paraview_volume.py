"""Times ParaView's volume rendering of one unstructured grid over an orbit of frames (run with pvbatch).

    PYTHONPATH=bench/.paraview/root/usr/lib/python3/dist-packages \
    xvfb-run -a pvbatch bench/paraview_volume.py FILE FIELD WIDTH HEIGHT CAMERA TF_JSON UNIT_DISTANCE FRAMES \
        [--mapper 'Projected tetra'] [--screenshot FRAME0.png] [--json OUT.json]

CAMERA is shellmarch's ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy (eye, focal point, view up, vertical view angle
in degrees). TF_JSON is a ParaView colour-map file ([{"RGBPoints": [...], "Points": [...]}]); its
colours are interpolated in RGB space, as shellmarch does. UNIT_DISTANCE is ScalarOpacityUnitDistance,
in world units. --mapper is the Volume representation's SelectMapper: 'Projected tetra', 'Z sweep',
'Bunyk ray cast' or 'Resample To Image' (ResampleToImage at SamplingDimensions, 128^3 by default,
then vtkSmartVolumeMapper); non-tetrahedral cells are tetrahedralized by the representation.

It loads the file (load_ms), renders frame 0 (first_ms: data delivery, tetrahedralization or
resampling, mapper set-up and one frame), saves it (--screenshot), then renders frames 1..FRAMES-1,
the camera turning 360/FRAMES degrees about the focal point around its view up before each, as
shellmarch's render --orbit FRAMES does (frames_ms). Each timing waits for the OpenGL commands to
finish (glFinish). Writes and prints one line of JSON.
"""
import argparse
import json
import statistics
import sys
import time

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, GetOpacityTransferFunction,
                             OpenDataFile, Render, SaveScreenshot, Show)
import paraview.simple


def parse_camera(text):
    parts = text.split(":")
    if len(parts) != 4:
        raise SystemExit("camera: expected ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy, got %r" % text)
    eye, look, up = ([float(v) for v in p.split(",")] for p in parts[:3])
    return eye, look, up, float(parts[3])


def vtk_mappers(view):
    """The VTK classes that drew the visible volumes: which mapper SelectMapper really chose."""
    import vtkmodules.vtkRenderingVolume  # noqa: F401 (wraps the mappers as their own classes)
    names = []
    volumes = view.GetRenderer().GetVolumes()
    volumes.InitTraversal()
    for _ in range(volumes.GetNumberOfItems()):
        volume = volumes.GetNextVolume()
        if volume.GetVisibility() and volume.GetMapper():
            mapper = volume.GetMapper()
            name = mapper.GetClassName()
            if hasattr(mapper, "GetRayCastFunction") and mapper.GetRayCastFunction():
                name += " (%s)" % mapper.GetRayCastFunction().GetClassName()
            names.append(name)
    return names


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("field")
    ap.add_argument("width", type=int)
    ap.add_argument("height", type=int)
    ap.add_argument("camera")
    ap.add_argument("tf")
    ap.add_argument("unit_distance", type=float)
    ap.add_argument("frames", type=int, help="orbit frames, the first one a warm-up (>= 1)")
    ap.add_argument("--mapper", default="Projected tetra")
    ap.add_argument("--screenshot", default="")
    ap.add_argument("--json", default="")
    a = ap.parse_args(argv)
    if a.frames < 1:
        raise SystemExit("frames: expected at least 1")

    # Render() resets the camera on the first call of a session: keep the camera that is set here.
    paraview.simple._funcs_internals.first_render = False

    t0 = time.perf_counter()
    reader = OpenDataFile(a.file)
    if reader is None:
        raise SystemExit("%s: ParaView has no reader for it" % a.file)
    reader.UpdatePipeline()
    load_ms = (time.perf_counter() - t0) * 1e3
    info = reader.GetDataInformation()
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
    available = list(rep.GetProperty("SelectMapper").Available)
    if a.mapper not in available:
        raise SystemExit("--mapper %r: this ParaView offers %s" % (a.mapper, available))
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

    eye, look, up, fovy = parse_camera(a.camera)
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
    if a.screenshot:
        SaveScreenshot(a.screenshot, view, ImageResolution=[a.width, a.height], TransparentBackground=0)
    camera = view.GetActiveCamera()
    frames_ms = []
    for _ in range(1, a.frames):
        # shellmarch's orbit turns the eye by -360/N about the up axis (right-handed); Azimuth by +angle.
        camera.Azimuth(-360.0 / a.frames)
        frames_ms.append(frame())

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
        "size": [a.width, a.height],
        "camera": a.camera,
        "mapper": a.mapper,
        "vtk_mapper": vtk_mappers(view),
        "sampling_dimensions": list(rep.SamplingDimensions) if a.mapper == "Resample To Image" else None,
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
