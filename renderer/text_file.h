// The small text inputs (transfer functions, sessions, viewer scripts), read whole with errors
// that name the file: not a regular file (a folder, a FIFO, which would block), too large, not
// readable, or, for JSON, nested deeper than any of ours, which would overflow the parser's stack.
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

}  // namespace sm

#endif
