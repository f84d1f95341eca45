// ParaView-style transfer functions: colour points and opacity points on the scalar axis, linear
// in between and clamped outside, read from and written to ParaView's colour-map JSON.
#pragma once

#include "shaders/shared/frame.h"

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <array>
#include <string>
#include <vector>

namespace sm {

struct TransferFunction {
    std::vector<glm::vec4> rgb;      // (x, r, g, b), x in data units, sorted by x
    std::vector<glm::vec2> opacity;  // (x, a), a per unit distance, sorted by x
};

// ParaView's "Cool to Warm" colours with a linear opacity ramp from 0 to 1, over [lo, hi].
TransferFunction default_transfer_function(double lo, double hi);

// The first colour map of a ParaView JSON file (`RGBPoints`, and `Points` as x, a, midpoint,
// sharpness); without `Points`, a linear ramp over the colour range. Throws InputError.
TransferFunction read_transfer_function(const std::string& path);
void write_transfer_function(const TransferFunction& tf, const std::string& path);

// Maps the function's x range linearly onto [lo, hi].
TransferFunction rescale(const TransferFunction& tf, double lo, double hi);

// r, g, b and a at scalar x.
glm::vec4 evaluate(const TransferFunction& tf, double x);

// The x range the table covers and SM_TF_SIZE samples of evaluate() spread evenly over it, ends
// included: a fixed size, so that frame settings are plain data a rank can send.
struct TransferTable {
    float lo = 0.0f, hi = 1.0f;
    std::array<glm::vec4, SM_TF_SIZE> entries{};
};
TransferTable tabulate(const TransferFunction& tf);

}  // namespace sm
