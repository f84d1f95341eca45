#include "app/image_io.h"

#include "renderer/mesh/dataset.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <glm/common.hpp>

#include <algorithm>
#include <iterator>
#include <cstdint>
#include <fstream>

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

void write_png_rgba8(const std::string& path, const std::vector<uint8_t>& rgba8, unsigned width, unsigned height) {
    if (!stbi_write_png(path.c_str(), int(width), int(height), 4, rgba8.data(), int(width * 4)))
        throw InputError(path + ": cannot write the PNG");
}

void write_png(const std::string& path, const std::vector<glm::vec4>& rgba, unsigned width, unsigned height, glm::vec3 background) {
    std::vector<uint8_t> rgba8 = over_background(rgba, background), rgb(size_t(width) * height * 3);
    for (size_t p = 0; p < rgba.size(); ++p)
        for (int k = 0; k < 3; ++k) rgb[3 * p + k] = rgba8[4 * p + k];
    if (!stbi_write_png(path.c_str(), int(width), int(height), 3, rgb.data(), int(width * 3)))
        throw InputError(path + ": cannot write the PNG");
}

void write_heatmap(const std::string& path, const std::vector<float>& values, unsigned width, unsigned height, float most) {
    write_png(path, heatmap_colors(values, most), width, height, glm::vec3(0.0f));
}

void write_raw(const std::string& path, const std::vector<glm::vec4>& rgba) {
    static_assert(sizeof(glm::vec4) == 16, "four float32 per pixel");
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(rgba.data()), std::streamsize(rgba.size() * sizeof(glm::vec4)));
    if (!out) throw InputError(path + ": cannot write the raw image");
}

}  // namespace sm
