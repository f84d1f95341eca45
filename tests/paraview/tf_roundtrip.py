"""ParaView 5.11 and shellmarch agree on colour maps. Run by tf_roundtrip.sh under pvbatch, with
the path of tf_tool as its argument.

(a) Maps shellmarch writes import into ParaView unchanged: after ImportPresets and ApplyPreset,
    the lookup table and opacity function hold the file's RGBPoints, Points, ColorSpace and
    NanColor, and ParaView's colours and opacities at shellmarch's samples are shellmarch's.
(b) A ParaView preset with a shaped opacity curve, exported by ExportTransferFunction, reads into
    shellmarch as ParaView holds it, and shellmarch's samples of it are ParaView's values.
(c) shellmarch's presets are ParaView's builtin ones, rescaled as ApplyPreset rescales them.
"""
import json
import os
import subprocess
import sys
import tempfile

from paraview.simple import ExportTransferFunction, GetColorTransferFunction, GetOpacityTransferFunction, ImportPresets

TOOL = sys.argv[1]
WORK = tempfile.mkdtemp(prefix="shellmarch-tf-paraview-")
PRESETS = ["Cool to Warm", "Viridis (matplotlib)", "Inferno (matplotlib)", "Grayscale", "X Ray", "Jet",
           "Rainbow Desaturated", "Black-Body Radiation"]
# shellmarch keeps about every eighth of the 256 entries of these two (see transfer_function.cpp).
SUBSAMPLED = {"Viridis (matplotlib)", "Inferno (matplotlib)"}
COLOUR_TOLERANCE = 1e-5  # shellmarch evaluates in double and stores float
failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def close(a, b, tolerance):
    return len(a) == len(b) and all(abs(x - y) <= tolerance * max(1.0, abs(y)) for x, y in zip(a, b))


def tool(*args):
    return subprocess.run([TOOL, *args], check=True, capture_output=True, text=True).stdout


def shellmarch_read(path):
    return json.loads(tool("read", path))


def worst_sample_errors(lut, pwf, samples):
    """Largest colour and opacity differences between ParaView and shellmarch's samples."""
    lut.Discretize = 0  # the function itself, not its 256-entry table
    colours, opacities = lut.GetClientSideObject(), pwf.GetClientSideObject()
    worst_colour = worst_opacity = 0.0
    for x, r, g, b, a in samples:
        rgb = [0.0, 0.0, 0.0]
        colours.GetColor(x, rgb)
        worst_colour = max(worst_colour, abs(rgb[0] - r), abs(rgb[1] - g), abs(rgb[2] - b))
        worst_opacity = max(worst_opacity, abs(opacities.GetValue(x) - a))
    return worst_colour, worst_opacity


def shellmarch_to_paraview(index, name):
    path = os.path.join(WORK, "a%d.json" % index)
    tool("write-preset", name, "250", "350", path)
    with open(path) as f:
        written = json.load(f)
    # Renamed so that ApplyPreset finds the imported map, not ParaView's builtin of that name.
    imported_name = "shellmarch " + name
    written[0]["Name"] = imported_name
    with open(path, "w") as f:
        json.dump(written, f)
    written = written[0]
    check(ImportPresets(path), "(a) %s: ImportPresets" % name)
    lut, pwf = GetColorTransferFunction("a%d" % index), GetOpacityTransferFunction("a%d" % index)
    check(lut.ApplyPreset(imported_name, False) and pwf.ApplyPreset(imported_name, False), "(a) %s: ApplyPreset" % name)
    check(close(list(lut.RGBPoints), written["RGBPoints"], 1e-12), "(a) %s: RGBPoints" % name)
    check(close(list(pwf.Points), written["Points"], 1e-12), "(a) %s: Points" % name)
    check(lut.ColorSpace == written["ColorSpace"], "(a) %s: ColorSpace %s" % (name, lut.ColorSpace))
    check(close(list(lut.NanColor), written["NanColor"], 1e-12), "(a) %s: NanColor" % name)
    colour, opacity = worst_sample_errors(lut, pwf, shellmarch_read(path)["Samples"])
    check(colour <= COLOUR_TOLERANCE and opacity <= 1e-6,
          "(a) %s: ParaView's colours and opacities at 101 x are shellmarch's (worst %.2g, %.2g)" % (name, colour, opacity))


def paraview_to_shellmarch():
    lut, pwf = GetColorTransferFunction("b"), GetOpacityTransferFunction("b")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.RescaleTransferFunction(-5.0, 40.0)
    pwf.Points = [-5.0, 0.0, 0.5, 0.0, 10.0, 0.2, 0.25, 0.7, 25.0, 0.9, 0.8, 0.3, 32.0, 0.5, 0.1, 1.0, 40.0, 0.4, 0.5, 0.0]
    path = os.path.join(WORK, "b.json")
    check(ExportTransferFunction(lut, pwf, "from ParaView", path), "(b) ExportTransferFunction")
    read = shellmarch_read(path)
    check(read["Name"] == "from ParaView" and read["ColorSpace"] == lut.ColorSpace, "(b) Name and ColorSpace")
    check(close(read["RGBPoints"], list(lut.RGBPoints), 1e-6), "(b) RGBPoints (%d points)" % (len(lut.RGBPoints) // 4))
    check(close(read["Points"], list(pwf.Points), 1e-6), "(b) Points with midpoints and sharpness")
    colour, opacity = worst_sample_errors(lut, pwf, read["Samples"])
    check(colour <= COLOUR_TOLERANCE and opacity <= 1e-6,
          "(b) shellmarch's colours and opacities at 101 x are ParaView's (worst %.2g, %.2g)" % (colour, opacity))
    # shellmarch's 35-point Viridis against ParaView's 256 points, both in Diverging space.
    own = os.path.join(WORK, "b_preset.json")
    tool("write-preset", "Viridis (matplotlib)", "-5", "40", own)
    colour, _ = worst_sample_errors(lut, pwf, shellmarch_read(own)["Samples"])
    check(colour <= 0.0065, "(b) shellmarch's Viridis preset is within 0.0065 of ParaView's (worst %.2g)" % colour)


def presets_are_paraviews(index, name):
    path = os.path.join(WORK, "c%d.json" % index)
    tool("write-preset", name, "250", "350", path)
    with open(path) as f:
        ours = json.load(f)[0]
    lut = GetColorTransferFunction("c%d" % index)
    lut.RescaleTransferFunction(250.0, 350.0)
    lut.ApplyPreset(name, True)
    theirs = list(lut.RGBPoints)
    points = [theirs[i:i + 4] for i in range(0, len(theirs), 4)]
    mine = [ours["RGBPoints"][i:i + 4] for i in range(0, len(ours["RGBPoints"]), 4)]
    if name not in SUBSAMPLED:
        check(len(mine) == len(points), "(c) %s: %d points" % (name, len(points)))
    matched = all(any(close(p, q, 1e-6) for q in points) for p in mine)
    check(matched, "(c) %s: each of shellmarch's %d points is one of ParaView's, rescaled" % (name, len(mine)))
    check(ours["ColorSpace"] == lut.ColorSpace, "(c) %s: ColorSpace %s" % (name, lut.ColorSpace))


for i, name in enumerate(PRESETS):
    shellmarch_to_paraview(i, name)
paraview_to_shellmarch()
for i, name in enumerate(PRESETS):
    presets_are_paraviews(i, name)

print("%d failures" % len(failures) if failures else "all ok")
sys.exit(1 if failures else 0)
