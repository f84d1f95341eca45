// What a run writes, so that nothing is left half-done: each output goes first to a temporary
// file beside it, every write and the close are checked, and only when the whole run has
// succeeded are the temporaries renamed onto their paths. A run that fails removes them.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sm {

// Refuses, before any work, a path whose folder does not exist or cannot be written, whose name
// the system refuses (too long), or that names something other than a regular file (a folder;
// a device such as /dev/full, more likely a slip than meant). A link is judged by its target, and
// one to a device or FIFO, such as /dev/stdout, is taken. Throws InputError naming the option and
// the path.
void check_output_path(const std::string& option, const std::string& path);

// Refuses two outputs, (option, path) each, that are one file, by its inode where it exists and
// else by the path its links and folders resolve to: the later would overwrite the earlier.
void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs);

// A run's outputs: (temporary, final path) in the order they were staged, the streams (outputs
// that cannot be staged: a link to a device or FIFO, such as /dev/stdout), and the folders the run
// made for them. Removes the temporaries, then those folders, when destroyed uncommitted.
struct StagedOutputs {
    struct Stream {
        std::string path, bytes, what;
    };
    std::vector<std::pair<std::string, std::string>> files;
    std::vector<Stream> streams;
    std::vector<std::string> folders;
    bool committed = false;
    StagedOutputs() = default;
    StagedOutputs(const StagedOutputs&) = delete;
    StagedOutputs& operator=(const StagedOutputs&) = delete;
    ~StagedOutputs();
};

// bytes for path, written to a temporary beside the file it names (beside a link's target: the
// link stays a link, as when any program writes through it), or kept for the commit if path is a
// stream. write_file's checks.
void stage_file(StagedOutputs& outputs, const std::string& path, const std::string& bytes, const std::string& what);

// Makes the folder path, if it is not there, for outputs to be staged in; an uncommitted run
// removes it again. Throws InputError naming the option.
void stage_folder(StagedOutputs& outputs, const std::string& option, const std::string& path);

// Writes the streams, then renames every temporary onto its path. Throws InputError naming the
// one that fails.
void commit_outputs(StagedOutputs& outputs);

}  // namespace sm
