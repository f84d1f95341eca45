// Writing frames: PNG over a background, and raw float RGBA.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <string>
#include <vector>

namespace sm {

// RGB over the background, converted to 8 bits only here. Throws InputError when it cannot write.
void write_png(const std::string& path, const std::vector<glm::vec4>& rgba, unsigned width, unsigned height, glm::vec3 background);

// A heat map of per-pixel values from 0 (black) through blue, red and yellow to `most` (white).
void write_heatmap(const std::string& path, const std::vector<float>& values, unsigned width, unsigned height, float most);

// float32 RGBA premultiplied, row-major from the top row, little-endian, no header.
void write_raw(const std::string& path, const std::vector<glm::vec4>& rgba);

}  // namespace sm
