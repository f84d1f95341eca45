#include "renderer/mesh/netcdf_size.h"

#include "renderer/mesh/dataset.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

namespace sm {
namespace {

// A big-endian reader over the header bytes (netCDF classic format specification, CDF-1/2/5).
struct Header {
    std::vector<unsigned char> bytes;
    size_t at = 0;
    bool wide = false;  // CDF-5: counts and sizes are 64-bit

    bool has(size_t n) const { return at + n <= bytes.size(); }
    uint64_t u(size_t n) {
        if (!has(n)) throw std::out_of_range("header");
        uint64_t v = 0;
        for (size_t k = 0; k < n; ++k) v = (v << 8) | bytes[at + k];
        at += n;
        return v;
    }
    uint64_t count() { return u(wide ? 8 : 4); }
    void skip(uint64_t n) {
        if (!has(n)) throw std::out_of_range("header");
        at += size_t(n);
    }
    void name() { skip((count() + 3) / 4 * 4); }
};

uint64_t type_size(uint64_t type) {
    switch (type) {
        case 1: case 2: case 7: return 1;    // byte, char, ubyte
        case 3: case 8: return 2;            // short, ushort
        case 4: case 5: case 9: return 4;    // int, float, uint
        case 6: case 10: case 11: return 8;  // double, int64, uint64
        default: throw std::out_of_range("type");
    }
}

void attributes(Header& h) {
    uint64_t tag = h.u(4), n = h.count();
    if (tag == 0) return;
    for (uint64_t i = 0; i < n; ++i) {
        h.name();
        uint64_t type = h.u(4), values = h.count();
        h.skip((values * type_size(type) + 3) / 4 * 4);
    }
}

// Where the data end according to the header, in bytes from the start of the file.
uint64_t data_end(Header& h, int version) {
    h.wide = version == 5;
    uint64_t numrecs = h.count();
    bool streaming = numrecs == (h.wide ? UINT64_MAX : 0xFFFFFFFFull);
    std::vector<uint64_t> dim_length;
    h.u(4);  // NC_DIMENSION, or zero when there are none (and then the count is zero too)
    for (uint64_t i = 0, n = h.count(); i < n; ++i) {
        h.name();
        dim_length.push_back(h.count());
    }
    attributes(h);
    uint64_t tag = h.u(4), nvars = h.count();
    if (tag == 0) return h.at;
    uint64_t end = 0, record_begin = UINT64_MAX, record_size = 0, record_vars = 0, record_unpadded = 0;
    for (uint64_t i = 0; i < nvars; ++i) {
        h.name();
        uint64_t ndims = h.count();
        bool record = false;
        uint64_t product = 1;
        for (uint64_t d = 0; d < ndims; ++d) {
            uint64_t id = h.count();
            uint64_t length = id < dim_length.size() ? dim_length[size_t(id)] : 0;
            if (d == 0 && length == 0) record = true;  // the unlimited dimension
            else product *= length;
        }
        attributes(h);
        uint64_t type = h.u(4), vsize = h.count(), begin = h.u(version == 1 ? 4 : 8);
        if (record) {
            record_begin = std::min(record_begin, begin);
            record_size += vsize;
            record_unpadded = product * type_size(type);
            ++record_vars;
        } else {
            end = std::max(end, begin + product * type_size(type));
        }
    }
    // A lone record variable is stored without padding between records.
    if (record_vars == 1) record_size = record_unpadded;
    if (record_vars > 0 && !streaming) end = std::max(end, record_begin + numrecs * record_size);
    return end;
}

}  // namespace

void check_netcdf_size(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    Header h;
    h.bytes.resize(1 << 20);
    in.read(reinterpret_cast<char*>(h.bytes.data()), std::streamsize(h.bytes.size()));
    h.bytes.resize(size_t(in.gcount()));
    if (h.bytes.size() < 4 || h.bytes[0] != 'C' || h.bytes[1] != 'D' || h.bytes[2] != 'F') return;  // HDF5 checks itself
    int version = h.bytes[3];
    if (version != 1 && version != 2 && version != 5) throw InputError(path + ": unknown netCDF version " + std::to_string(version));
    h.at = 4;
    uint64_t end;
    try {
        end = data_end(h, version);
    } catch (const std::out_of_range&) {
        throw InputError(path + ": the netCDF header is truncated or corrupt");
    }
    uint64_t size = std::filesystem::file_size(path);
    if (size < end)
        throw InputError(path + ": truncated: its header places data up to byte " + std::to_string(end) + " but the file has " +
                         std::to_string(size) + " bytes");
}

}  // namespace sm
