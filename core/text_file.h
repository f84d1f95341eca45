// The small text inputs (transfer functions, sessions, viewer scripts), read whole with errors
// that name the file: not a regular file (a folder, a FIFO, which would block), too large, not
// readable, or, for JSON, nested deeper than any of ours, which would overflow the parser's stack.
// And the writes of any output, every write and the close checked, with errors that say why.
#ifndef SM_TEXT_FILE_H
#define SM_TEXT_FILE_H

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace sm {

// The whole of a text file of at most 64 MiB; what says what it was to be ("the transfer
// function"). Throws InputError.
std::string read_text_file(const std::string& path, const std::string& what);

// text parsed as JSON, nested at most 64 deep; where names it in errors. Throws InputError.
nlohmann::json parse_json(const std::string& text, const std::string& where);

// "the folder F" that holds path, or "the working directory".
std::string folder_of(const std::string& path);

// errno in words for a failed write to path ("the disk is full"), with the folder where it is
// the folder that is missing.
std::string why_not_written(int error, const std::string& path);

// Writes bytes to path: 0, or the errno of the open, write or close that failed.
int write_bytes(const std::string& path, const std::string& bytes);

// Writes bytes to path; what names the output in errors ("the PNG"). Throws InputError saying
// what went wrong (the disk is full, the folder is gone).
void write_file(const std::string& path, const std::string& bytes, const std::string& what);

}  // namespace sm

#endif
