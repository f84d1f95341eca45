// Writes VTK's wavelet (vtkRTAnalyticSource, point field RTData) over -N..N on each axis,
// tetrahedralised (vtkDataSetTriangleFilter, 5 tets a voxel), as a .vtu: N = 23 gives 486,680
// tets, the viewer benchmark's 500k-tet mesh (docs/benchmarks.md). Built by hand, since no
// other target needs VTK's imaging and general filters:
//   g++ -O2 -std=c++17 bench/wavelet_tets.cpp -I/usr/include/vtk-9.1 -lvtkImagingCore-9.1 -lvtkFiltersGeneral-9.1 \
//       -lvtkIOXML-9.1 -lvtkCommonExecutionModel-9.1 -lvtkCommonDataModel-9.1 -lvtkCommonCore-9.1 -o build/wavelet_tets
//   build/wavelet_tets 23 build/wavelet_487k.vtu
#include <vtkDataSetTriangleFilter.h>
#include <vtkNew.h>
#include <vtkRTAnalyticSource.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: wavelet_tets N OUT.vtu\n");
        return 1;
    }
    const int n = std::atoi(argv[1]);
    vtkNew<vtkRTAnalyticSource> wavelet;
    wavelet->SetWholeExtent(-n, n, -n, n, -n, n);
    vtkNew<vtkDataSetTriangleFilter> tets;
    tets->SetInputConnection(wavelet->GetOutputPort());
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputConnection(tets->GetOutputPort());
    writer->SetFileName(argv[2]);
    writer->SetDataModeToBinary();
    if (!writer->Write()) return 1;
    std::printf("%s: %lld tets\n", argv[2], static_cast<long long>(tets->GetOutput()->GetNumberOfCells()));
    return 0;
}
