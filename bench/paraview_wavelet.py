"""Writes the 61^3 wavelet, tetrahedralised (1.08M tets, point field RTData), as a .vtu (run with pvbatch).

    PYTHONPATH=bench/.paraview/root/usr/lib/python3/dist-packages xvfb-run -a pvbatch bench/paraview_wavelet.py OUT.vtu

ParaView's Wavelet source (vtkRTAnalyticSource, WholeExtent -30..30 on each axis, its other
settings at their defaults), then Tetrahedralize (vtkDataSetTriangleFilter): 5 tets per voxel.
"""
import os
import sys

from paraview.simple import SaveData, Tetrahedralize, Wavelet

out = sys.argv[1]
tets = Tetrahedralize(Input=Wavelet(WholeExtent=[-30, 30, -30, 30, -30, 30]))
tets.UpdatePipeline()
tmp = out + ".part.vtu"
SaveData(tmp, proxy=tets, DataMode="Binary", CompressorType="ZLib")
os.replace(tmp, out)  # never leave a half-written file under the final name
print("paraview_wavelet: %s: %d cells, %d points" % (out, tets.GetDataInformation().GetNumberOfCells(),
                                                    tets.GetDataInformation().GetNumberOfPoints()))
