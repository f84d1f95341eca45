"""Prints {"bounds": [xmin, xmax, ymin, ymax, zmin, zmax], "cells": N, "points": N, "ranges": {ARRAY: [lo, hi]}}
of a dataset (run with pvbatch). ranges: the point arrays' ranges (vectors: of their magnitude)."""
import json
import sys

from paraview.simple import OpenDataFile

reader = OpenDataFile(sys.argv[1])
if reader is None:
    raise SystemExit("%s: ParaView has no reader for it" % sys.argv[1])
reader.UpdatePipeline()
info = reader.GetDataInformation()
ranges = {}
for name in reader.PointData.keys():
    array = reader.PointData[name]
    ranges[name] = list(array.GetRange(-1 if array.GetNumberOfComponents() > 1 else 0))
print(json.dumps({"bounds": list(info.GetBounds()), "cells": info.GetNumberOfCells(),
                  "points": info.GetNumberOfPoints(), "ranges": ranges}))
