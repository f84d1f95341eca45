#include "app/image_io.h"

#include "renderer/mesh/dataset.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cstdint>
#include <fstream>

namespace sm {

void write_png(const std::string& path, const std::vector<glm::vec4>& rgba, unsigned width, unsigned height, glm::vec3 background) {
    std::vector<uint8_t> rgb(size_t(width) * height * 3);
    for (size_t p = 0; p < rgba.size(); ++p) {
        glm::vec3 c = glm::vec3(rgba[p]) + (1.0f - rgba[p].w) * background;
        for (int k = 0; k < 3; ++k) rgb[3 * p + k] = uint8_t(std::clamp(c[k], 0.0f, 1.0f) * 255.0f + 0.5f);
    }
    if (!stbi_write_png(path.c_str(), int(width), int(height), 3, rgb.data(), int(width * 3)))
        throw InputError(path + ": cannot write the PNG");
}

void write_raw(const std::string& path, const std::vector<glm::vec4>& rgba) {
    static_assert(sizeof(glm::vec4) == 16, "four float32 per pixel");
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(rgba.data()), std::streamsize(rgba.size() * sizeof(glm::vec4)));
    if (!out) throw InputError(path + ": cannot write the raw image");
}

}  // namespace sm
