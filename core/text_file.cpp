#include "core/text_file.h"

#include "core/errors.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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

std::string folder_of(const std::string& path) {
    fs::path folder = fs::path(path).parent_path();
    return folder.empty() ? "the working directory" : "the folder " + folder.string();
}

std::string why_not_written(int error, const std::string& path) {
    if (error == ENOSPC) return "the disk is full";
    if (error == EDQUOT) return "the disk quota is used up";
    if (error == ENOENT) return folder_of(path) + " does not exist";
    return std::strerror(error);
}

int write_bytes(const std::string& path, const std::string& bytes) {
    int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) return errno;
    for (size_t done = 0; done < bytes.size();) {
        ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            int error = n < 0 ? errno : ENOSPC;
            close(fd);
            return error;
        }
        done += size_t(n);
    }
    return close(fd) == 0 ? 0 : errno;
}

void write_file(const std::string& path, const std::string& bytes, const std::string& what) {
    if (int error = write_bytes(path, bytes)) throw InputError(path + ": cannot write " + what + ": " + why_not_written(error, path));
}

}  // namespace sm
