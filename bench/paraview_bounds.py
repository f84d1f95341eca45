"""Prints {"bounds": [xmin, xmax, ymin, ymax, zmin, zmax], "cells": N, "points": N} of a .vtu (run with pvbatch)."""
import json
import sys

from paraview.simple import XMLUnstructuredGridReader

reader = XMLUnstructuredGridReader(FileName=[sys.argv[1]])
reader.UpdatePipeline()
info = reader.GetDataInformation()
print(json.dumps({"bounds": list(info.GetBounds()), "cells": info.GetNumberOfCells(),
                  "points": info.GetNumberOfPoints()}))
