#include "app/image_io.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <glm/common.hpp>

#include <algorithm>
#include <iterator>
#include <cstdint>
#include <stdexcept>

namespace sm {

std::vector<uint8_t> over_background(const std::vector<glm::vec4>& rgba, glm::vec3 background) {
    std::vector<uint8_t> out(rgba.size() * 4, 255);
    for (size_t p = 0; p < rgba.size(); ++p) {
        glm::vec3 c = glm::vec3(rgba[p]) + (1.0f - rgba[p].w) * background;
        for (int k = 0; k < 3; ++k) out[4 * p + k] = uint8_t(std::clamp(c[k], 0.0f, 1.0f) * 255.0f + 0.5f);
    }
    return out;
}

std::vector<float> sum_counts(const std::vector<std::vector<unsigned>>& per_rank) {
    std::vector<float> all(per_rank.empty() ? 0 : per_rank[0].size(), 0.0f);
    for (const auto& c : per_rank)
        for (size_t p = 0; p < c.size(); ++p) all[p] += float(c[p]);
    return all;
}

std::vector<glm::vec4> heatmap_colors(const std::vector<float>& values, float most) {
    static const glm::vec3 ramp[] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}};
    constexpr int last = int(std::size(ramp)) - 1;
    std::vector<glm::vec4> rgba(values.size());
    for (size_t p = 0; p < values.size(); ++p) {
        float x = most > 0.0f ? std::clamp(values[p] / most, 0.0f, 1.0f) * float(last) : 0.0f;
        int k = std::min(int(x), last - 1);
        rgba[p] = glm::vec4(glm::mix(ramp[k], ramp[k + 1], x - float(k)), 1.0f);
    }
    return rgba;
}

namespace {

void append(void* context, void* data, int size) { static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size)); }

std::string png(const uint8_t* pixels, unsigned width, unsigned height, int channels) {
    std::string bytes;
    if (!stbi_write_png_to_func(append, &bytes, int(width), int(height), channels, pixels, int(width) * channels))
        throw std::runtime_error("stb could not encode a " + std::to_string(width) + "x" + std::to_string(height) + " PNG");
    return bytes;
}

}  // namespace

std::string png_rgba8(const std::vector<uint8_t>& rgba8, unsigned width, unsigned height) { return png(rgba8.data(), width, height, 4); }

std::string png_rgb(const std::vector<glm::vec4>& rgba, unsigned width, unsigned height, glm::vec3 background) {
    std::vector<uint8_t> rgba8 = over_background(rgba, background), rgb(size_t(width) * height * 3);
    for (size_t p = 0; p < rgba.size(); ++p)
        for (int k = 0; k < 3; ++k) rgb[3 * p + k] = rgba8[4 * p + k];
    return png(rgb.data(), width, height, 3);
}

std::string heatmap_png(const std::vector<float>& values, unsigned width, unsigned height, float most) {
    return png_rgb(heatmap_colors(values, most), width, height, glm::vec3(0.0f));
}

std::string raw_rgba(const std::vector<glm::vec4>& rgba) {
    static_assert(sizeof(glm::vec4) == 16, "four float32 per pixel");
    return std::string(reinterpret_cast<const char*>(rgba.data()), rgba.size() * sizeof(glm::vec4));
}

}  // namespace sm
