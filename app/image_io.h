// Writing frames: PNG over a background, and raw float RGBA.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <string>
#include <vector>

namespace sm {

// RGB over the background, converted to 8 bits only here. Throws InputError when it cannot write.
void write_png(const std::string& path, const std::vector<glm::vec4>& rgba, unsigned width, unsigned height, glm::vec3 background);

// float32 RGBA premultiplied, row-major from the top row, little-endian, no header.
void write_raw(const std::string& path, const std::vector<glm::vec4>& rgba);

}  // namespace sm
