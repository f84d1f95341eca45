#include "app/output_files.h"

#include "core/errors.h"
#include "core/text_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <map>

namespace sm {
namespace fs = std::filesystem;

namespace {

// The file a path's links lead to, which need not exist yet (a dangling link is written through
// too, as a shell's > does).
fs::path target_of(fs::path p) {
    std::error_code ec;
    for (int hops = 0; hops < 40 && fs::is_symlink(p, ec); ++hops) {
        fs::path next = fs::read_symlink(p, ec);
        if (ec) break;
        p = p.parent_path() / next;
    }
    return p;
}

// An output that cannot be staged and renamed: a link to a device or FIFO (/dev/stdout).
bool is_stream(const std::string& path) {
    std::error_code ec;
    fs::file_status s = fs::status(path, ec);
    return fs::is_symlink(path, ec) && fs::exists(s) && !fs::is_regular_file(s) && !fs::is_directory(s);
}

// Where an output will land, to tell two outputs that are one file apart from two that are not.
std::string identity(const std::string& path) {
    struct stat st{};
    if (stat(path.c_str(), &st) == 0) return "inode " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    std::error_code ec;
    fs::path target = target_of(path), resolved = fs::weakly_canonical(target, ec);
    return "path " + (ec ? target.lexically_normal() : resolved).string();
}

}  // namespace

void check_output_path(const std::string& option, const std::string& path) {
    auto refuse = [&](const std::string& why) { throw InputError(option + " " + path + ": " + why); };
    if (is_stream(path)) {
        if (access(path.c_str(), W_OK) != 0) refuse(why_not_written(errno, path));
        return;
    }
    fs::path p = target_of(path);
    std::error_code ec;
    fs::file_status s = fs::status(p, ec);
    if (ec && ec.value() != ENOENT) refuse(why_not_written(ec.value(), p));
    fs::path folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    if (!fs::is_directory(folder, ec)) refuse(folder_of(p) + " does not exist");
    if (access(folder.c_str(), W_OK) != 0) refuse(folder_of(p) + " is not writable");
    if (fs::exists(s) && !fs::is_regular_file(s)) refuse("not a regular file (a folder or a device); give a file to write");
}

void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs) {
    std::map<std::string, size_t> seen;
    for (size_t i = 0; i < outputs.size(); ++i) {
        auto [first, fresh] = seen.emplace(identity(outputs[i].second), i);
        if (fresh) continue;
        const auto& [option, path] = outputs[first->second];
        throw InputError(option + " " + path + " and " + outputs[i].first + " " + outputs[i].second + " name the same file");
    }
}

StagedOutputs::~StagedOutputs() {
    if (committed) return;
    std::error_code ec;
    for (const auto& [temporary, path] : files) fs::remove(temporary, ec);
    for (auto folder = folders.rbegin(); folder != folders.rend(); ++folder) fs::remove(*folder, ec);
}

void stage_folder(StagedOutputs& outputs, const std::string& option, const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return;
    if (fs::exists(path, ec)) throw InputError(option + " " + path + ": not a folder");
    if (!fs::create_directory(path, ec)) throw InputError(option + " " + path + ": cannot create the folder (" + ec.message() + ")");
    outputs.folders.push_back(path);
}

void stage_file(StagedOutputs& outputs, const std::string& path, const std::string& bytes, const std::string& what) {
    if (is_stream(path)) {
        outputs.streams.push_back({path, bytes, what});
        return;
    }
    fs::path target = target_of(path);
    // A short name of its own, so that a path near the longest name allowed still stages.
    std::string name = ".shellmarch-" + std::to_string(getpid()) + "-" + std::to_string(outputs.files.size()) + ".partial";
    std::string temporary = (target.parent_path() / name).string();
    outputs.files.emplace_back(temporary, target.string());
    if (int error = write_bytes(temporary, bytes)) throw InputError(path + ": cannot write " + what + ": " + why_not_written(error, target));
}

void commit_outputs(StagedOutputs& outputs) {
    // The streams first: they are the writes that can still fail, and then no file has been renamed.
    for (const StagedOutputs::Stream& s : outputs.streams) write_file(s.path, s.bytes, s.what);
    for (const auto& [temporary, path] : outputs.files) {
        std::error_code ec;
        fs::rename(temporary, path, ec);
        if (ec) throw InputError(path + ": cannot move the finished output into place (" + ec.message() + ")");
    }
    outputs.committed = true;
}

}  // namespace sm
