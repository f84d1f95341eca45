#include "app/output_files.h"

#include "renderer/mesh/dataset.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace sm {
namespace fs = std::filesystem;

void check_output_path(const std::string& option, const std::string& path) {
    std::error_code ec;
    fs::path p(path), folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    if (!fs::is_directory(folder, ec)) throw InputError(option + " " + path + ": the folder " + folder.string() + " does not exist");
    if (access(folder.c_str(), W_OK) != 0) throw InputError(option + " " + path + ": the folder " + folder.string() + " is not writable");
    if (fs::exists(p, ec) && !fs::is_regular_file(p, ec))
        throw InputError(option + " " + path + ": not a regular file (a folder or a device); give a file to write");
}

void write_file(const std::string& path, const std::string& bytes, const std::string& what) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) throw InputError(path + ": cannot write " + what + " (is the disk full?)");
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
    std::string temporary = path + ".partial-" + std::to_string(getpid());
    outputs.files.emplace_back(temporary, path);
    try {
        write_file(temporary, bytes, what);
    } catch (const InputError&) {
        throw InputError(path + ": cannot write " + what + " (is the disk full?)");
    }
}

void commit_outputs(StagedOutputs& outputs) {
    for (const auto& [temporary, path] : outputs.files) {
        std::error_code ec;
        fs::rename(temporary, path, ec);
        if (ec) throw InputError(path + ": cannot move the finished output into place (" + ec.message() + ")");
    }
    outputs.committed = true;
}

}  // namespace sm
