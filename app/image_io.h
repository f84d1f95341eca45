// Frames as files: PNG over a background, and raw float RGBA.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sm {

// Premultiplied RGBA over the background, as 8-bit RGBA with alpha 255: what --out writes and
// the viewer shows, converted to 8 bits only here.
std::vector<uint8_t> over_background(const std::vector<glm::vec4>& rgba, glm::vec3 background);

// Per pixel, the sum of every rank's fragment counts.
std::vector<float> sum_counts(const std::vector<std::vector<unsigned>>& per_rank);

// Per-pixel values from 0 (black) through blue, red and yellow to `most` (white), opaque.
std::vector<glm::vec4> heatmap_colors(const std::vector<float>& values, float most);

// The bytes of the files these images are written as (app/output_files.h writes them).
// RGB PNG over the background.
std::string png_rgb(const std::vector<glm::vec4>& rgba, unsigned width, unsigned height, glm::vec3 background);
// PNG of 8-bit RGBA rows from the top.
std::string png_rgba8(const std::vector<uint8_t>& rgba8, unsigned width, unsigned height);
// heatmap_colors as an RGB PNG.
std::string heatmap_png(const std::vector<float>& values, unsigned width, unsigned height, float most);
// float32 RGBA premultiplied, row-major from the top row, little-endian, no header.
std::string raw_rgba(const std::vector<glm::vec4>& rgba);

}  // namespace sm
