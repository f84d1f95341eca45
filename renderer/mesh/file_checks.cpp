#include "renderer/mesh/file_checks.h"

#include "core/errors.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <string_view>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

namespace sm {
namespace {

// A file mapped read-only, for checks that look at a few of its bytes without reading it all.
class MappedFile {
public:
    explicit MappedFile(const std::string& path) {
        int fd = ::open(path.c_str(), O_RDONLY);
        if (fd < 0) throw InputError(path + ": cannot be opened");
        off_t size = ::lseek(fd, 0, SEEK_END);
        void* at = size > 0 ? ::mmap(nullptr, size_t(size), PROT_READ, MAP_PRIVATE, fd, 0) : MAP_FAILED;
        ::close(fd);
        if (at == MAP_FAILED) throw InputError(path + ": cannot be read");
        text = std::string_view(static_cast<const char*>(at), size_t(size));
    }
    ~MappedFile() { ::munmap(const_cast<char*>(text.data()), text.size()); }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    std::string_view text;
};

// A compressed array's header (block count, block size, last block's size) that VTK's parser
// would follow out of bounds: no blocks but a last one with bytes crashed it (found by
// tests/fuzz/fuzz_mesh), as would a last block larger than a block.
bool inconsistent_blocks(double blocks, double block, double last) { return (blocks == 0 && last > 0) || last > block; }

// The sizes at the head of each array of a .vtu's raw appended data (VTK's writers' default),
// checked against the file before VTK's XML parser allocates for them: a block count or size
// broken in a compressed header had it allocate gigabytes (found by tests/fuzz/fuzz_mesh).
// Uncompressed, the header is the array's byte count; compressed, it is the block count, the
// block size, the last block's size, then each block's compressed size.
void check_appended_headers(const std::string& path, std::string_view head, std::string_view file) {
    const double bytes = double(file.size());
    size_t appended = head.find("<AppendedData encoding=\"raw\"");
    if (appended == std::string_view::npos) return;
    size_t marker = head.find('_', appended);
    if (marker == std::string_view::npos) return;
    const double start = double(marker + 1);
    const bool wide = head.find("header_type=\"UInt64\"") < appended;
    const bool compressed = head.find("compressor=") < appended;
    const size_t word = wide ? 8 : 4;
    auto broken = [&](const std::string& what) {
        throw InputError(path + ": the appended data's " + what + " does not fit the file's " + std::to_string(uint64_t(bytes)) +
                         " bytes: a broken or truncated file");
    };
    auto read_word = [&](double at) {
        if (at + double(word) > bytes) broken("array header");
        uint64_t value = 0;
        std::memcpy(&value, file.data() + size_t(at), word);
        return double(value);
    };
    for (size_t at = head.find("offset=\""); at != std::string_view::npos && at < appended; at = head.find("offset=\"", at + 1)) {
        double offset = std::strtod(std::string(head.substr(at + 8, 32)).c_str(), nullptr);
        if (!(offset >= 0) || start + offset > bytes) broken("array offset " + std::to_string(offset));
        double here = start + offset;
        if (!compressed) {
            if (read_word(here) > bytes) broken("array size");
            continue;
        }
        double blocks = read_word(here), block = read_word(here + double(word)), last = read_word(here + 2.0 * double(word));
        if (blocks * double(word) > bytes) broken("block count " + std::to_string(uint64_t(blocks)));
        if (inconsistent_blocks(blocks, block, last))
            throw InputError(path + ": an appended array's compression header is broken: a broken or edited file");
        if ((blocks * block + last) > bytes * 1032.0) broken("uncompressed size");
        double sum = 0;
        for (double b = 0; b < blocks; ++b) sum += read_word(here + (3.0 + b) * double(word));
        if (sum > bytes) broken("compressed size");
    }
}

// The value of name="..." in an XML tag; empty if it has none.
std::string attribute(std::string_view tag, const std::string& name) {
    size_t at = tag.find(" " + name + "=\"");
    if (at == std::string_view::npos) return "";
    size_t from = at + name.size() + 3, to = tag.find('"', from);
    return to == std::string_view::npos ? "" : std::string(tag.substr(from, to - from));
}

size_t word_size(const std::string& vtk_type) {
    if (vtk_type == "Int8" || vtk_type == "UInt8") return 1;
    if (vtk_type == "Int16" || vtk_type == "UInt16") return 2;
    if (vtk_type == "Int64" || vtk_type == "UInt64" || vtk_type == "Float64") return 8;
    return 4;
}

// The first words of an array's binary header (see check_appended_headers): one uncompressed,
// three compressed; false where they do not fit in the bytes given.
bool header_words(std::string_view h, size_t word, bool compressed, double (&w)[3]) {
    const size_t n = compressed ? 3 : 1;
    if (h.size() < n * word) return false;
    for (size_t i = 0; i < 3; ++i) {
        uint64_t value = 0;
        if (i < n) std::memcpy(&value, h.data() + i * word, word);
        w[i] = double(value);
    }
    return true;
}

// The uncompressed byte count in an array's binary header; -1 where it does not fit.
double header_bytes(std::string_view h, size_t word, bool compressed) {
    double w[3];
    if (!header_words(h, word, compressed, w)) return -1;
    if (!compressed) return w[0];
    return w[0] == 0 ? 0 : (w[0] - 1) * w[1] + (w[2] > 0 ? w[2] : w[1]);
}

std::string base64_head(std::string_view text, size_t bytes) {
    static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    uint32_t bits = 0;
    int count = 0;
    for (char c : text) {
        size_t v = alphabet.find(c);
        if (v == std::string::npos) break;
        bits = (bits << 6) | uint32_t(v);
        if ((count += 6) >= 8) {
            count -= 8;
            out += char((bits >> count) & 0xff);
            if (out.size() == bytes) break;
        }
    }
    return out;
}

// How many values a DataArray holds by its own data: ascii tokens, or the byte count in the
// header of its inline base64 or raw appended data; -1 where that cannot be told.
double array_values(std::string_view file, size_t tag_begin, size_t tag_end, size_t appended_start, bool base64_appended,
                    size_t header_word, bool compressed) {
    std::string_view tag = file.substr(tag_begin, tag_end - tag_begin);
    std::string format = attribute(tag, "format");
    size_t word = word_size(attribute(tag, "type"));
    size_t body = tag_end + 1;
    if (format == "ascii") {
        double tokens = 0;
        bool in_token = false;
        for (size_t i = body; i < file.size() && file[i] != '<'; ++i) {
            bool space = std::isspace(static_cast<unsigned char>(file[i])) != 0;
            if (!space && !in_token) ++tokens;
            in_token = !space;
        }
        return tokens;
    }
    size_t data = std::string_view::npos;
    bool base64 = true;
    if (format == "binary") {
        data = file.find_first_not_of(" \t\r\n", body);
    } else if (format == "appended" && appended_start != std::string_view::npos) {
        double offset = std::strtod(attribute(tag, "offset").c_str(), nullptr);
        if (offset >= 0 && appended_start + offset < double(file.size())) data = appended_start + size_t(offset);
        base64 = base64_appended;
    }
    if (data == std::string_view::npos) return -1;
    const size_t header = 3 * header_word;
    double bytes = header_bytes(base64 ? base64_head(file.substr(data, 64), header) : file.substr(data, header), header_word, compressed);
    return bytes < 0 ? -1 : std::floor(bytes / double(word));
}

// Each piece's NumberOfPoints and NumberOfCells held against its Points and types arrays: VTK
// reads as many values as the header claims, so a claim smaller than the data drops cells and
// points without a word.
void check_counts_match_arrays(const std::string& path, std::string_view file) {
    size_t appended = file.find("<AppendedData");
    size_t xml_end = appended == std::string_view::npos ? file.size() : appended;
    size_t appended_start = appended == std::string_view::npos ? appended : file.find('_', appended);
    if (appended_start != std::string_view::npos) ++appended_start;
    const bool base64 = appended != std::string_view::npos &&
                        attribute(file.substr(appended, file.find('>', appended) - appended), "encoding") == "base64";
    size_t vtkfile = std::min(file.find("<VTKFile"), xml_end);
    std::string_view root = file.substr(vtkfile, std::min(file.find('>', vtkfile), xml_end) - vtkfile);
    const size_t header_word = attribute(root, "header_type") == "UInt64" ? 8 : 4;
    const bool compressed = !attribute(root, "compressor").empty();
    // The first DataArray of a section, or the one of that name.
    auto find_array = [&](size_t section, const char* section_end, const std::string& name) {
        size_t end = std::min(xml_end, file.find(section_end, section));
        for (size_t tag = file.find("<DataArray", section); tag < end; tag = file.find("<DataArray", tag + 1)) {
            size_t close = file.find('>', tag);
            if (close >= end) break;
            if (name.empty() || attribute(file.substr(tag, close - tag), "Name") == name) return std::pair{tag, close};
        }
        return std::pair{std::string_view::npos, std::string_view::npos};
    };
    auto check = [&](std::pair<size_t, size_t> array, const char* claim, double claimed, double each, const char* what) {
        if (array.first == std::string_view::npos) return;
        double values = array_values(file, array.first, array.second, appended_start, base64, header_word, compressed);
        if (values >= 0 && values != claimed * each)
            throw InputError(path + ": the header claims " + claim + "=" + std::to_string(uint64_t(claimed)) + " but its data holds " +
                             std::to_string(uint64_t(values / each)) + " " + what + ": a file edited or written inconsistently");
    };
    if (compressed) {
        for (size_t tag = file.find("<DataArray"); tag < xml_end; tag = file.find("<DataArray", tag + 1)) {
            size_t close = file.find('>', tag);
            if (close >= xml_end || attribute(file.substr(tag, close - tag), "format") != "binary") continue;
            size_t data = file.find_first_not_of(" \t\r\n", close + 1);
            if (data == std::string_view::npos) continue;
            double w[3];
            if (header_words(base64_head(file.substr(data, 64), 3 * header_word), header_word, true, w) &&
                inconsistent_blocks(w[0], w[1], w[2]))
                throw InputError(path + ": an inline array's compression header is broken: a broken or edited file");
        }
    }
    for (size_t piece = file.find("<Piece"); piece < xml_end; piece = file.find("<Piece", piece + 1)) {
        std::string_view tag = file.substr(piece, file.find('>', piece) - piece);
        size_t points = file.find("<Points>", piece), cells = file.find("<Cells>", piece);
        if (points < xml_end)
            check(find_array(points, "</Points>", ""), "NumberOfPoints", std::strtod(attribute(tag, "NumberOfPoints").c_str(), nullptr),
                  3.0, "points");
        if (cells < xml_end)
            check(find_array(cells, "</Cells>", "types"), "NumberOfCells", std::strtod(attribute(tag, "NumberOfCells").c_str(), nullptr),
                  1.0, "cells");
    }
}

// Each DataArray's NumberOfComponents times its tuples (its piece's points or cells, by the
// section it is in; NumberOfTuples in field data), held to what the file can hold: VTK allocates
// for the claim before it reads a value, and a billion components took gigabytes for a 13 KB file.
void check_array_claims(const std::string& path, std::string_view file, double most) {
    const size_t xml_end = std::min(file.size(), file.find("<AppendedData"));
    double points = 0, cells = 0, tuples = 0;
    bool field_data = false;
    for (size_t at = file.find('<'); at < xml_end; at = file.find('<', at + 1)) {
        std::string_view tag = file.substr(at, std::min(file.find('>', at), xml_end) - at);
        auto number = [&](const char* name) { return std::strtod(attribute(tag, name).c_str(), nullptr); };
        auto starts = [&](std::string_view name) { return tag.substr(0, name.size()) == name; };
        if (starts("<Piece")) points = number("NumberOfPoints"), cells = number("NumberOfCells");
        if (starts("<PointData") || starts("<Points") || starts("<CellData") || starts("<Cells") || starts("<FieldData")) {
            field_data = starts("<FieldData");
            tuples = starts("<Point") ? points : cells;
        }
        if (!starts("<DataArray")) continue;
        // VTK reads the count as an int with istream: "1e9" is 1, and no count is 1.
        const std::string text = attribute(tag, "NumberOfComponents");
        const double components = text.empty() ? 1.0 : double(std::strtoll(text.c_str(), nullptr, 10));
        const double n = field_data ? number("NumberOfTuples") : tuples;
        if (components * n > most)
            throw InputError(path + ": the DataArray '" + attribute(tag, "Name").substr(0, 40) + "' claims NumberOfComponents=" + text.substr(0, 40) +
                             " for " + std::to_string(uint64_t(std::max(n, 0.0))) + " tuples, more than the file's " +
                             std::to_string(file.size()) + " bytes can hold: a broken or edited file");
    }
}

// Whether `word` (any case) starts at `at` in the file.
bool word_at(std::string_view file, size_t at, std::string_view word) {
    if (at > file.size() || word.size() > file.size() - at) return false;
    // The checks ask this at every byte of files of hundreds of megabytes: ASCII case by hand,
    // not the locale's tolower (a tenth of info's time on a 92 MB .vtk).
    for (size_t k = 0; k < word.size(); ++k) {
        char c = file[at + k];
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
        if (c != word[k]) return false;
    }
    return true;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// A legacy .vtk's data layout, as VTK's reader finds it in the header.
bool legacy_binary(std::string_view file) {
    return file.substr(0, std::min(file.size(), size_t(512))).find("\nBINARY") != std::string_view::npos;
}

// Where VTK starts reading words: the end of the title line (the second); npos without one.
size_t legacy_after_title(std::string_view file) {
    size_t title = file.find('\n');
    return title == std::string_view::npos ? title : file.find('\n', title + 1);
}

// Reads an integer at `pos` (after blanks) the way VTK's reader does, with istream's >>: a sign,
// '+' too, then digits. from_chars alone stops at a '+', where VTK reads on ("1+32" is 1, then 32).
template <typename Int>
bool read_legacy_int(std::string_view file, size_t& pos, Int& value) {
    pos = file.find_first_not_of(" \t\r\n", pos);
    if (pos == std::string_view::npos) return false;
    size_t from = pos;
    if (file[from] == '+' && from + 1 < file.size() && std::isdigit(static_cast<unsigned char>(file[from + 1]))) ++from;
    auto [end, ec] = std::from_chars(file.data() + from, file.data() + file.size(), value);
    if (ec != std::errc()) return false;
    pos = size_t(end - file.data());
    return true;
}

// The cells after a CELLS keyword at `keyword` (see check_legacy_cells).
void check_legacy_cells_at(const std::string& path, std::string_view file, bool binary, size_t keyword) {
    size_t pos = file.find_first_of(" \t\r\n", keyword);
    uint64_t n = 0, size = 0;
    if (pos == std::string_view::npos || !read_legacy_int(file, pos, n) || !read_legacy_int(file, pos, size)) return;  // VTK stops there, with an error
    size_t eol = file.find('\n', pos);
    const size_t data = eol == std::string_view::npos ? file.size() : eol + 1;
    size_t first = file.find_first_not_of(" \t\r\n", pos);
    if (first != std::string_view::npos && file.substr(first, 7) == "OFFSETS") return;
    // Only a count that would take VTK past the section is refused: a value that is no number, or
    // a file that ends first, stops VTK's reader with an error of its own.
    auto overflow = [&](uint64_t cell, const std::string& why) {
        throw InputError(path + ": CELLS " + std::to_string(n) + " " + std::to_string(size) + ": cell " + std::to_string(cell) + " " +
                         why + ": a broken or edited file");
    };
    uint64_t used = 0;  // values of the section taken by the cells so far
    size_t at = pos;    // ascii: where the next value starts
    auto next = [&](long long& value) {
        if (binary) {
            size_t offset = data + size_t(used) * 4;
            if (offset + 4 > file.size()) return false;
            const unsigned char* b = reinterpret_cast<const unsigned char*>(file.data() + offset);
            value = int32_t(uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | uint32_t(b[3]));
        } else if (!read_legacy_int(file, at, value)) {
            return false;
        }
        ++used;
        return true;
    };
    for (uint64_t cell = 0; cell < n; ++cell) {
        if (used >= size) overflow(cell, "lies beyond the section's " + std::to_string(size) + " values");
        long long points = 0;
        if (!next(points)) return;
        if (points < 0 || used + uint64_t(points) > size) overflow(cell, "claims " + std::to_string(points) + " points, more than the section holds");
        if (binary) {
            used += uint64_t(points);
            continue;
        }
        for (long long k = 0; k < points; ++k) {
            long long id;
            if (!next(id)) return;
        }
    }
}

// A legacy .vtk's cells in the layout before version 5 (CELLS n size, then each cell's point
// count and ids), walked before VTK reads them: VTK's reader trusts each cell's count and writes
// past its array where one is broken (found by tests/fuzz/fuzz_mesh: valgrind shows the invalid
// write in vtkDataReader::ReadCellsLegacy). Every place VTK could take for the keyword is walked:
// it reads words, a word that starts with "cells" in any case is the keyword, and a number read
// before it stops where its digits do ("234CELLS1" is 234, then the keyword). The title line is
// not read that way. The 5.x layout (OFFSETS, CONNECTIVITY) is left to VTK.
void check_legacy_cells(const std::string& path, std::string_view file) {
    const bool binary = legacy_binary(file);
    const size_t from = legacy_after_title(file);
    if (from == std::string_view::npos) return;  // no line after the title: VTK finds no cells
    for (size_t at = from; at + 5 <= file.size(); ++at)
        if (word_at(file, at, "cells")) check_legacy_cells_at(path, file, binary, at);
}

// Bytes per value of a legacy array type in a binary file; 0 for a type VTK does not know, -1 for
// one whose values this check does not walk (strings, variants, bits).
int legacy_value_bytes(std::string type) {
    for (char& c : type) c = char(std::tolower(static_cast<unsigned char>(c)));
    static const std::map<std::string, int> bytes = {
        {"char", 1},         {"signed_char", 1}, {"unsigned_char", 1}, {"short", 2},        {"unsigned_short", 2},
        {"int", 4},          {"unsigned_int", 4}, {"long", 4},         {"unsigned_long", 4}, {"vtktypeint64", 8},
        {"vtktypeuint64", 8}, {"vtkidtype", 4},  {"float", 4},         {"double", 8},       {"bit", -1},
        {"string", -1},      {"utf8_string", -1}, {"variant", -1}};
    auto it = bytes.find(type);
    return it == bytes.end() ? 0 : it->second;
}

// The word after the blanks at `pos`; pos moves past it.
std::string_view next_word(std::string_view file, size_t& pos) {
    while (pos < file.size() && is_space(file[pos])) ++pos;
    size_t from = pos;
    while (pos < file.size() && !is_space(file[pos])) ++pos;
    return file.substr(from, pos - from);
}

// The word before the one that `at` is in.
std::string_view word_before(std::string_view file, size_t at) {
    while (at > 0 && !is_space(file[at - 1])) --at;
    while (at > 0 && is_space(file[at - 1])) --at;
    size_t end = at;
    while (at > 0 && !is_space(file[at - 1])) --at;
    return file.substr(at, end - at);
}

// Thrown by the walk of a word in the data sections that VTK would not read as a FIELD block.
struct NotAFieldBlock {};

// The FIELD block whose keyword word starts at `keyword` (see check_legacy_sections): returns where
// it ends, or npos where the rest of the file cannot be walked (values this check does not read).
// A claim the file cannot hold is refused anywhere; a block VTK cannot read only where `strict`.
size_t check_legacy_field_at(const std::string& path, std::string_view file, bool binary, size_t keyword, bool strict) {
    size_t pos = keyword;
    auto word = [&]() { return next_word(file, pos); };
    auto refuse = [&](const std::string& why) {
        size_t line = size_t(std::count(file.begin(), file.begin() + std::ptrdiff_t(keyword), '\n')) + 1;
        throw InputError(path + ": the FIELD block on line " + std::to_string(line) + " " + why + ": a broken or edited file");
    };
    auto broken = [&](const std::string& why) {
        if (!strict) throw NotAFieldBlock{};
        refuse(why);
    };
    // Read as VTK reads it, up to the first byte that is no digit: "1000000000x" claims a billion.
    auto count = [&](const std::string& what) {
        const size_t from = pos;
        int64_t n = 0;
        if (!read_legacy_int(file, pos, n)) {
            pos = from;
            std::string_view w = word();
            if (w.empty()) broken("ends where its number of " + what + " should be");
            broken("gives '" + std::string(w.substr(0, 40)) + "' as its number of " + what + ", not a count");
        }
        if (n > int64_t(file.size()))
            refuse("claims " + std::to_string(n) + " " + what + ", more than the file's " + std::to_string(file.size()) + " bytes can hold");
        if (n < 0 || (pos < file.size() && !is_space(file[pos]))) {
            pos = from;
            broken("gives '" + std::string(word().substr(0, 40)) + "' as its number of " + what + ", not a count");
        }
        return uint64_t(n);
    };
    word();  // the keyword
    if (word().empty()) broken("has no name");
    const uint64_t arrays = count("arrays");
    for (uint64_t a = 0; a < arrays; ++a) {
        std::string_view name = word();
        if (name.empty()) broken("ends before its array " + std::to_string(a));
        if (name == "NULL_ARRAY") continue;
        const std::string array = "array '" + std::string(name.substr(0, 40)) + "'";
        const uint64_t components = count("components of " + array);
        const uint64_t tuples = count("tuples of " + array);
        const std::string type(word());
        const uint64_t values = components * tuples;
        if (values > file.size())
            refuse("gives " + array + " " + std::to_string(components) + " x " + std::to_string(tuples) + " values, which its file cannot hold");
        const int bytes = legacy_value_bytes(type);
        if (bytes == 0) broken("gives " + array + " the type '" + type.substr(0, 40) + "', which VTK does not read");
        if (components == 0) broken("gives " + array + " no components");
        if (bytes < 0) return std::string_view::npos;
        if (binary) {
            pos = file.find('\n', pos);
            if (pos == std::string_view::npos || pos + 1 + values * uint64_t(bytes) > file.size()) broken("ends inside the values of " + array);
            pos += 1 + values * uint64_t(bytes);
        } else {
            for (uint64_t v = 0; v < values; ++v) {
                std::string_view w = word();
                double x = 0.0;
                auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
                if (w.empty() || ec != std::errc() || end != w.data() + w.size() || w.find_first_not_of("0123456789+-.eE") != std::string_view::npos)
                    broken("has '" + std::string(w.substr(0, 40)) + "' as value " + std::to_string(v) + " of " + array + ", not a number");
            }
        }
        size_t next = pos;
        while (next < file.size() && is_space(file[next])) ++next;
        if (word_at(file, next, "metadata")) {  // up to the blank line that ends it
            size_t blank = file.find("\n\n", next);
            pos = blank == std::string_view::npos ? file.size() : blank + 1;
        }
    }
    return pos;
}

// The counts of the CELLS and CELL_TYPES sections, as VTK reads them; -1 until one is read.
struct CellCounts {
    int64_t cells = -1, types = -1;
};

// A CELLS or CELL_TYPES keyword at `at`, its count held to the other's: VTK reads a type for
// each cell, past the end of a CELL_TYPES that lists fewer (each run a random type).
void check_cell_count_at(const std::string& path, std::string_view file, size_t at, CellCounts& counts) {
    const bool types = word_at(file, at, "cell_types");
    if (!types && !word_at(file, at, "cells")) return;
    size_t pos = file.find_first_of(" \t\r\n", at);
    int64_t n = 0;
    if (pos == std::string_view::npos || !read_legacy_int(file, pos, n)) return;  // VTK stops there, with an error
    if (n > int64_t(file.size()))
        throw InputError(path + ": " + (types ? "CELL_TYPES" : "CELLS") + " claims " + std::to_string(n) + " entries, more than the file's " +
                         std::to_string(file.size()) + " bytes can hold: a broken or truncated file");
    int64_t size = 0;
    if (!types && read_legacy_int(file, pos, size) && word_at(file, file.find_first_not_of(" \t\r\n", pos), "offsets"))
        n = std::max<int64_t>(n - 1, 0);  // the 5.x layout counts offsets, one more than cells
    (types ? counts.types : counts.cells) = n;
    if (counts.types >= 0 && counts.cells >= 0 && counts.types != counts.cells)
        throw InputError(path + ": CELL_TYPES lists " + std::to_string(counts.types) + " types for " + std::to_string(counts.cells) +
                         " cells: a broken or edited file");
}

// Words after which VTK's data sections read a name, not a keyword ("SCALARS field_T float").
bool name_follows(std::string_view word) {
    for (const char* keyword : {"scalars", "color_scalars", "vectors", "normals", "tensors", "tensors6", "texture_coordinates",
                                "lookup_table", "global_ids", "pedigree_ids", "edge_flags"})
        if (word.size() == std::strlen(keyword) && word_at(word, 0, keyword)) return true;
    return false;
}

bool attribute_at(std::string_view file, size_t at) {
    return word_at(file, at, "scalars") || word_at(file, at, "color_scalars") || word_at(file, at, "lookup_table");
}

// The SCALARS, COLOR_SCALARS or LOOKUP_TABLE header at `at` in a data section of `tuples` tuples:
// its components (or a table's colours) held to the file before VTK allocates for them. Returns
// where to go on from: past a SCALARS header's own LOOKUP_TABLE, which names no size.
size_t check_attribute_at(const std::string& path, std::string_view file, size_t at, int64_t tuples) {
    const bool scalars = word_at(file, at, "scalars"), table = word_at(file, at, "lookup_table");
    size_t pos = at;
    const std::string keyword(next_word(file, pos));
    next_word(file, pos);  // the name
    if (scalars) next_word(file, pos);  // the type
    const size_t count_at = pos;
    std::string_view count = next_word(file, pos);
    if (scalars && word_at(count, 0, "lookup_table")) {
        next_word(file, pos);
        return pos;
    }
    // VTK reads a SCALARS header's count with atoi, the others with istream: both stop at the first non-digit.
    const double each = double(std::strtoll(std::string(count.substr(0, 24)).c_str(), nullptr, 10));
    const double claimed = each * (table ? 4.0 : double(tuples));
    if (claimed > double(file.size()))
        throw InputError(path + ": " + keyword.substr(0, 40) + " on line " +
                         std::to_string(std::count(file.begin(), file.begin() + std::ptrdiff_t(at), '\n') + 1) + " claims " +
                         std::string(count.substr(0, 40)) + (table ? " colours" : " components for each of " + std::to_string(tuples) + " tuples") +
                         ", more than the file's " + std::to_string(file.size()) + " bytes can hold: a broken or edited file");
    if (scalars && word_at(file, file.find_first_not_of(" \t\r\n", pos), "lookup_table")) {
        next_word(file, pos);
        next_word(file, pos);
        return pos;
    }
    return count_at;
}

// An ASCII legacy .vtk's points: each of the 3n values after POINTS n TYPE must start with a
// number. VTK's reader, stopped by a word with none among them, reads on and dereferences null
// (found by tests/fuzz/fuzz_mesh: a value "-field..." in spx.vtk's points, SEGV in ReadMeshSimple).
// A number with a word glued on ("0.field") VTK reads as the number, then the word: the other
// checks walk that.
void check_legacy_points(const std::string& path, std::string_view file) {
    if (legacy_binary(file)) return;
    const size_t from = legacy_after_title(file);
    if (from == std::string_view::npos) return;
    // VTK lowers a word's case before it compares it with a keyword.
    for (size_t at = from; at + 6 <= file.size(); ++at) {
        if (!word_at(file, at, "points") || (at > 0 && !is_space(file[at - 1]))) continue;
        size_t pos = at + 6;
        uint64_t n = 0;
        if (!read_legacy_int(file, pos, n)) continue;
        next_word(file, pos);  // the type
        for (uint64_t k = 0; k < 3 * n; ++k) {
            std::string_view word = next_word(file, pos);
            if (word.empty()) return;  // the file ends first: VTK says so itself
            std::string text(word);
            char* end = nullptr;
            std::strtod(text.c_str(), &end);
            if (end == text.c_str())
                throw InputError(path + ": POINTS " + std::to_string(n) + ": value " + std::to_string(k) + " is '" +
                                 text.substr(0, 40) + "', not a number: a broken or edited file");
            if (end != text.c_str() + text.size()) return;  // VTK takes the number and reads the rest as its next word
        }
        return;
    }
}

// A legacy .vtk walked before VTK reads it, as far as its sizes go. A word VTK could take for a
// keyword is one at the start of a word, or right after a number's digits ("0.field" is 0., then
// the keyword). In the geometry (before POINT_DATA or CELL_DATA), a FIELD block VTK cannot read
// is refused: its reader goes on with no field data and dereferences it (found by
// tests/fuzz/fuzz_mesh: a SIGSEGV in vtkUnstructuredGridReader::ReadMeshSimple); after it, VTK
// checks what it read, and only claims the file cannot hold are refused (a billion FIELD arrays
// or SCALARS components took gigabytes).
void check_legacy_sections(const std::string& path, std::string_view file) {
    const bool binary = legacy_binary(file);
    CellCounts counts;
    bool data = false;
    int64_t tuples = 0;
    for (size_t at = legacy_after_title(file); at != std::string_view::npos && at < file.size(); ++at) {
        const char before = file[at - 1];
        if (!is_space(before) && !std::isdigit(static_cast<unsigned char>(before)) && before != '.') continue;
        const bool field = word_at(file, at, "field"), attribute = data && attribute_at(file, at);
        if (data && (field || attribute) && name_follows(word_before(file, at))) continue;
        if (is_space(before) && (word_at(file, at, "point_data") || word_at(file, at, "cell_data"))) {
            data = true;
            size_t pos = file.find_first_of(" \t\r\n", at);
            if (pos == std::string_view::npos || !read_legacy_int(file, pos, tuples)) tuples = 0;
        } else if (field) {
            try {
                at = check_legacy_field_at(path, file, binary, at, !data);
            } catch (const NotAFieldBlock&) {
                continue;
            }
            if (at == std::string_view::npos) return;
        } else if (!data) {
            check_cell_count_at(path, file, at, counts);
        } else if (attribute) {
            at = check_attribute_at(path, file, at, tuples);
        }
    }
}

// The counts a .vtu (NumberOfPoints, NumberOfCells) or legacy .vtk (POINTS n, CELLS n size)
// header claims, checked against the file before VTK allocates for them: a negative count
// crashes VTK's XML reader, and a count far beyond what the file's bytes can hold makes the
// readers allocate gigabytes for a file of a few hundred bytes. Every claimed value takes at
// least a byte, or a 1032th of one compressed (zlib's best ratio).
// An EnSight .case file walked line by line against the format's grammar before VTK's reader
// reads it. That reader loops for ever on a line it expects in no section ("Vgold" after the
// GEOMETRY line), and on a VARIABLE line it half parses ("scalar per no: f mesh.f") keeps a file
// name without its description and dereferences null (both found by tests/fuzz/fuzz_mesh). A
// section starts where VTK's reader starts one: at a line that begins with its keyword.
void check_ensight_case(const std::string& path, std::string_view file) {
    auto fail = [&](int n, const std::string& line, const std::string& why) {
        throw InputError(path + ": line " + std::to_string(n) + ", '" + line.substr(0, 60) + "', " + why);
    };
    if (file.size() > (1u << 20)) throw InputError(path + ": " + std::to_string(file.size()) + " bytes: not an EnSight case file (those are a few lines)");
    static const std::regex words(R"(\S+)");
    static const std::regex number(R"([-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?)");
    static const std::regex geometry(R"((model|measured|match|boundary|rigid_body):([ \t]+[0-9]+){0,2}[ \t]+\S+([ \t]+\S+)?[ \t]*)");
    static const std::regex variable(
        R"((constant per case( file)?:.*)|((scalar|vector|tensor symm|tensor asym|tensor) per (node|element|measured node):([ \t]+[0-9]+){0,2}[ \t]+\S+[ \t]+\S+[ \t]*))");
    static const std::regex time_line(
        R"((time set:[ \t]+[0-9]+.*)|((number of steps|filename start number|filename increment):[ \t]+[0-9]+[ \t]*)|((filename numbers|time values):.*))");
    static const std::regex file_line(R"(((file set|filename index|number of steps):[ \t]+[0-9]+[ \t]*))");
    static const std::regex script_line(R"(metadata:[ \t]+\S+[ \t]*)");
    const char* sections[] = {"FORMAT", "GEOMETRY", "VARIABLE", "TIME", "FILE", "SCRIPTS"};
    std::istringstream lines{std::string(file)};
    std::string line, section;
    std::set<std::string> seen;
    bool numbers_follow = false;  // after "time values:" or "filename numbers:", lines of numbers
    double steps_most = 0;
    for (int n = 1; std::getline(lines, line); ++n) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        // VTK reads a line into 256 bytes; a longer one it splits where no grammar expects it.
        if (line.size() > 255) fail(n, line, "is longer than the 255 characters a case file line may have");
        auto starts = std::find_if(std::begin(sections), std::end(sections), [&](const char* k) { return line.rfind(k, 0) == 0; });
        if (starts != std::end(sections)) {
            section = *starts;
            // VTK's reader reads a second VARIABLE section over the first and loses track of it.
            if (!seen.insert(section).second) fail(n, line, "starts a second " + section + " section");
            numbers_follow = false;
            continue;
        }
        if (section.empty()) fail(n, line, "comes before the FORMAT section an EnSight case file starts with");
        const bool all_numbers = std::all_of(std::sregex_iterator(line.begin(), line.end(), words), std::sregex_iterator(),
                                             [](const std::smatch& w) { return std::regex_match(w.str(), number); });
        bool ok = false;
        if (section == "FORMAT") ok = line.rfind("type:", 0) == 0;
        else if (section == "GEOMETRY") ok = std::regex_match(line, geometry);
        else if (section == "VARIABLE") ok = std::regex_match(line, variable);
        else if (section == "TIME") ok = std::regex_match(line, time_line) || (numbers_follow && all_numbers);
        else if (section == "FILE") ok = std::regex_match(line, file_line);
        else if (section == "SCRIPTS") ok = std::regex_match(line, script_line);
        if (!ok) fail(n, line, "is not a line of an EnSight Gold case file's " + section + " section (complex variables are not read)");
        if (section == "TIME") {
            if (line.rfind("time values:", 0) == 0 || line.rfind("filename numbers:", 0) == 0) numbers_follow = true;
            else if (!all_numbers) numbers_follow = false;
            if (line.rfind("number of steps:", 0) == 0) steps_most = std::max(steps_most, std::strtod(line.c_str() + 16, nullptr));
        }
    }
    // VTK allocates the steps' time values before it reads them: a billion steps is gigabytes.
    if (steps_most > double(file.size()))
        throw InputError(path + ": claims " + std::to_string(uint64_t(steps_most)) + " time steps, more than its " +
                         std::to_string(file.size()) + " bytes can list");
}

// A Fluent case or data file is sections in parentheses, "(ID (header)(body))". One that ends
// inside a section (a truncated file) VTK's reader reads as far as it goes without a word: cells
// without their nodes, a field without its values. A binary section's body holds any bytes, so
// only a text file is counted through (strings aside); a binary one must at least end a section.
void check_fluent_file(const std::string& path, std::string_view file) {
    const size_t first = file.find_first_not_of(" \t\r\n");
    if (first == std::string_view::npos || file[first] != '(')
        throw InputError(path + ": not a Fluent file: Fluent case and data files are sections in parentheses, such as (0 \"a comment\")");
    const bool text = std::all_of(file.begin(), file.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return (u >= 32 && u < 127) || c == '\n' || c == '\r' || c == '\t';
    });
    if (!text) {
        if (file[file.find_last_not_of(" \t\r\n")] != ')') throw InputError(path + ": ends inside a section: a truncated file");
        return;
    }
    long depth = 0, line = 1;
    bool quoted = false;
    for (char c : file) {
        if (c == '\n') ++line;
        if (c == '"') quoted = !quoted;
        if (quoted) continue;
        if (c == '(') ++depth;
        if (c == ')' && --depth < 0) throw InputError(path + ": line " + std::to_string(line) + " closes a section that was not opened");
    }
    if (depth > 0 || quoted)
        throw InputError(path + ": ends inside a section (" + std::to_string(depth) + " left open at line " + std::to_string(line) +
                         "): a truncated file");
}

}  // namespace

void check_claimed_sizes(const std::string& path, Format format) {
    if (format == Format::Fluent) {
        // The .dat beside the case, where there is one, as VTK's reader names it.
        for (const std::string& file : {path, path.substr(0, path.size() - 3) + "dat"}) {
            std::error_code ec;
            if (file != path && !std::filesystem::is_regular_file(file, ec)) continue;
            if (file != path && std::filesystem::file_size(file, ec) == 0) throw InputError(file + ": the file is empty");
            MappedFile mapped(file);
            check_fluent_file(file, mapped.text);
        }
        return;
    }
    if (format == Format::EnSight) {
        MappedFile mapped(path);
        check_ensight_case(path, mapped.text);
        return;
    }
    if (format != Format::Vtu && format != Format::LegacyVtk) return;
    MappedFile mapped(path);
    const std::string_view file = mapped.text;
    const std::string head(file.substr(0, 64 * 1024));
    const double bytes = double(file.size());
    const bool compressed = head.find("compressor=") != std::string::npos;
    const double most = bytes * (compressed ? 1032.0 : 1.0);
    auto check = [&](const std::string& claim, const std::string& text, double values_each) {
        char* end = nullptr;
        double n = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || !(n >= 0) || n != std::floor(n))
            throw InputError(path + ": the header claims " + claim + " '" + text + "', not a count");
        if (n * values_each > most)
            throw InputError(path + ": the header claims " + claim + " " + text + ", more than its " + std::to_string(uint64_t(bytes)) +
                             " bytes can hold: a broken or truncated file");
    };
    if (format == Format::Vtu) {
        check_appended_headers(path, head, file);
        for (const char* attribute : {"NumberOfPoints=\"", "NumberOfCells=\""}) {
            for (size_t at = head.find(attribute); at != std::string::npos; at = head.find(attribute, at + 1)) {
                size_t from = at + std::strlen(attribute), to = head.find('"', from);
                if (to == std::string::npos) break;
                std::string name(attribute, std::strlen(attribute) - 2);
                check(name, head.substr(from, to - from), name == "NumberOfPoints" ? 3.0 : 2.0);
            }
        }
        check_counts_match_arrays(path, file);
        check_array_claims(path, file, most);
    } else if (format == Format::LegacyVtk) {
        std::istringstream lines(head);
        std::string line;
        while (std::getline(lines, line)) {
            std::istringstream words(line);
            std::string keyword, n, size;
            words >> keyword >> n >> size;
            if (keyword == "POINTS") check("POINTS", n, 3.0);
            if (keyword == "CELLS") check("CELLS size", size, 1.0);
            if (keyword == "CELLS" || keyword == "POINT_DATA" || keyword == "CELL_DATA") break;
        }
        check_legacy_points(path, file);
        check_legacy_cells(path, file);
        check_legacy_sections(path, file);
    }
}

}  // namespace sm
