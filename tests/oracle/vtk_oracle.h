// An independent image oracle for shellmarch's ray marcher.
//
// It implements the project's rendering contract with VTK alone: VTK reads the mesh, VTK's
// vtkStaticCellLocator finds the 3-D cell that holds each sample point and VTK's cell shape
// functions interpolate the point field there. It shares no code with the renderer (nothing from
// renderer/ or shaders/ is included), so the two can check each other.
//
// Contract (all in double precision):
//   camera   f = normalize(look - eye), r = normalize(cross(f, up)), u = cross(r, f);
//            pixel (i, j), i from the left, j from the top, ray through the pixel centre:
//            h = tan(fovy/2), sx = (2(i+0.5)/W - 1) h W/H, sy = (1 - 2(j+0.5)/H) h,
//            dir = normalize(f + sx r + sy u)
//   samples  t_k = k dt (k integer, t never accumulated), x_k = eye + t_k dir, for t_k in
//            [0, t_far], t_far = where the ray leaves the dataset's bounding box
//   value    VTK interpolation of the per-point value (|vector| per point for multi-component
//            arrays) in the 3-D cell (tetra, voxel, hexahedron, wedge, pyramid) that holds x_k;
//            samples in no such cell contribute nothing; 2-D and other cells are ignored
//   colour   ParaView-style piecewise-linear RGB and opacity, clamped to the end values
//   alpha    1 - (1 - a)^(dt / unit_distance)
//   blend    front to back, premultiplied: C += (1-A) alpha c; A += (1-A) alpha; the ray stops
//            once A >= termination (after the sample that crossed it)
//   output   W*H*4 floats (C.r, C.g, C.b, A), row-major, row 0 = the top row, no background
#pragma once

#include <array>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

namespace oracle {

struct Camera {
    std::array<double, 3> eye, look, up;
    double fovy_deg;
};

struct TransferFunction {
    std::vector<std::array<double, 4>> rgb;      // x, r, g, b
    std::vector<std::array<double, 2>> opacity;  // x, a
};

struct Params {
    int width = 64, height = 64;
    double dt = 0.01, unit_distance = 1.0, termination = 0.99;
    std::string field;  // point array name
};

// file: .vtu, legacy .vtk, .pvtu (all pieces merged), or .pvd (its first DataSet entry, read by
// extension); throws std::runtime_error on failure.
std::vector<float> render(const std::string& file, const Params& params, const Camera& camera,
                          const TransferFunction& tf);

// The same on an already-loaded grid (not modified).
std::vector<float> render(vtkUnstructuredGrid* grid, const Params& params, const Camera& camera,
                          const TransferFunction& tf);

}  // namespace oracle
