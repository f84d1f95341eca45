#include "renderer/text_file.h"

#include "renderer/mesh/dataset.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace sm {
namespace fs = std::filesystem;

std::string read_text_file(const std::string& path, const std::string& what) {
    constexpr uintmax_t limit = uintmax_t(64) << 20;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": no such file (" + what + ")");
    if (!fs::is_regular_file(path, ec)) throw InputError(path + ": not a regular file (a folder, FIFO or device), for " + what);
    if (fs::file_size(path, ec) > limit) throw InputError(path + ": larger than 64 MiB, too large for " + what);
    std::ifstream in(path, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad() || !in.is_open()) throw InputError(path + ": cannot read " + what);
    return text;
}

nlohmann::json parse_json(const std::string& text, const std::string& where) {
    constexpr int most = 64;
    int depth = 0;
    bool quoted = false, escaped = false;
    for (char c : text) {
        if (quoted) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') quoted = false;
        } else if (c == '"') {
            quoted = true;
        } else if (c == '[' || c == '{') {
            if (++depth > most) throw InputError(where + ": JSON nested deeper than " + std::to_string(most) + " levels");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    try {
        return nlohmann::json::parse(text, nullptr, true, false);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(where + ": not valid JSON (" + e.what() + ")");
    }
}

}  // namespace sm
