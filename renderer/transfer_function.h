// ParaView-style transfer functions: colour points and opacity points on the scalar axis, blended
// as vtkColorTransferFunction and vtkPiecewiseFunction blend them and clamped outside, read from
// and written to ParaView's colour-map JSON, and ParaView's presets.
#pragma once

#include "shaders/shared/abi.h"

#include <glm/ext/vector_double4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json_fwd.hpp>

#include <array>
#include <string>
#include <vector>

namespace sm {

// One opacity point, as vtkPiecewiseFunction holds it; midpoint and sharpness shape the curve to
// the next point (0.5 and 0 make it linear).
struct OpacityPoint {
    double x;                // data units: double, for a field riding on a large offset
    float y;                 // opacity per unit distance, 0 to 1
    float midpoint = 0.5f;   // fraction of the way to the next point where y is halfway to its y
    float sharpness = 0.0f;  // 0: linear, 1: a step at the midpoint
};

struct TransferFunction {
    std::string name = "shellmarch";        // ParaView's "Name"
    std::string color_space = "RGB";        // how colours blend: "RGB", "Diverging", "Lab" or "HSV"
    glm::vec3 nan_color{1.0f, 1.0f, 0.0f};  // r, g, b of NaN samples; ParaView's default
    std::vector<glm::dvec4> rgb;            // (x, r, g, b), x in data units, sorted by x
    std::vector<OpacityPoint> opacity;      // sorted by x
};

// ParaView's "Cool to Warm" colours with a linear opacity ramp from 0 to 1, over [lo, hi], blended
// in RGB rather than in ParaView's Diverging space: the image tests' VTK oracle blends in RGB.
TransferFunction default_transfer_function(double lo, double hi);

// ParaView 5.11's presets of these names, rescaled onto [lo, hi] as ParaView rescales a preset
// to a data range, with a linear opacity ramp from 0 to 1 over [lo, hi]. Throws InputError for
// any other name.
std::vector<std::string> preset_names();
TransferFunction preset(const std::string& name, double lo, double hi);

// A ParaView colour map: one map, or the first of an array of them. Honours Name, ColorSpace
// (default RGB), NanColor, RGBPoints, and Points as x, a, midpoint, sharpness (without them, a
// linear ramp over the colour range). Throws InputError naming `where` (a file, or the part of a
// session file) and the problem.
TransferFunction parse_transfer_function(const nlohmann::json& j, const std::string& where);
TransferFunction read_transfer_function(const std::string& path);

// An array of one ParaView colour map: Name, ColorSpace, NanColor, RGBPoints (x, r, g, b) and
// Points (x, a, midpoint, sharpness). Throws InputError if the function is not valid.
std::string transfer_function_json(const TransferFunction& tf);
void write_transfer_function(const TransferFunction& tf, const std::string& path);

// Maps the function's x range linearly onto [lo, hi].
TransferFunction rescale(const TransferFunction& tf, double lo, double hi);

// r, g, b and a at scalar x; at NaN, nan_color and no opacity, so that a hole in the data hides
// nothing behind it. Throws InputError for an unknown colour space.
glm::vec4 evaluate(const TransferFunction& tf, double x);

// The x range the table covers and SM_TF_SIZE samples of evaluate() spread evenly over it, ends
// included: a fixed size, so that frame settings are plain data a rank can send.
struct TransferTable {
    double lo = 0.0, hi = 1.0;  // data units
    std::array<glm::vec4, SM_TF_SIZE> entries{};
};
TransferTable tabulate(const TransferFunction& tf);

}  // namespace sm
