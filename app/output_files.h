// What a run writes, so that nothing is left half-done: each output goes first to a temporary
// file beside it, every write and the close are checked, and only when the whole run has
// succeeded are the temporaries renamed onto their paths. A run that fails removes them.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sm {

// Refuses, before any work, a path whose folder does not exist or cannot be written, or that
// names something other than a regular file (a folder; a device such as /dev/full, which a
// rename would replace). Throws InputError naming the option and the path.
void check_output_path(const std::string& option, const std::string& path);

// Writes bytes to path, checking every write and the close; what names the output in errors
// ("the PNG"). Throws InputError.
void write_file(const std::string& path, const std::string& bytes, const std::string& what);

// A run's outputs: (temporary, final path) in the order they were staged, and the folders the
// run made for them. Removes the temporaries, then those folders, when destroyed uncommitted.
struct StagedOutputs {
    std::vector<std::pair<std::string, std::string>> files;
    std::vector<std::string> folders;
    bool committed = false;
    StagedOutputs() = default;
    StagedOutputs(const StagedOutputs&) = delete;
    StagedOutputs& operator=(const StagedOutputs&) = delete;
    ~StagedOutputs();
};

// bytes for path, written to a temporary beside it (write_file's checks).
void stage_file(StagedOutputs& outputs, const std::string& path, const std::string& bytes, const std::string& what);

// Makes the folder path, if it is not there, for outputs to be staged in; an uncommitted run
// removes it again. Throws InputError naming the option.
void stage_folder(StagedOutputs& outputs, const std::string& option, const std::string& path);

// Renames every temporary onto its path. Throws InputError naming the one that fails.
void commit_outputs(StagedOutputs& outputs);

}  // namespace sm
