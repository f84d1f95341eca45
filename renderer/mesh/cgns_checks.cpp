#include "renderer/mesh/cgns_checks.h"

#include "core/errors.h"

#include <vtk_cgns.h>
// clang-format off
#include VTK_CGNS(cgnslib.h)
#include VTK_CGNS(cgns_io.h)
// clang-format on

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace sm {
namespace {

// ---------------------------------------------------------------------------------------------
// The bytes before HDF5 reads them: its signature, and the end of file its superblock claims (a
// truncated file fails HDF5's open, and VTK's reader then ends the process).

void check_hdf5_head(const std::string& path) {
    std::error_code ec;
    const uint64_t size = std::filesystem::file_size(path, ec);
    unsigned char head[64] = {};
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(head), sizeof head);
    const size_t got = size_t(in.gcount());
    static const unsigned char signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
    if (got < 8 || std::memcmp(head, signature, 8) != 0) {
        if (std::string_view(reinterpret_cast<const char*>(head), got).find("ADF Database") != std::string_view::npos)
            throw InputError(path + ": a CGNS file in the old ADF format; shellmarch reads CGNS/HDF5 files (convert it with the CGNS "
                                    "tools' adf2hdf)");
        throw InputError(path + ": not a CGNS file: CGNS/HDF5 files start with HDF5's signature (\\x89HDF\\r\\n\\x1a\\n), this one "
                                "does not");
    }
    // Superblock versions 0 and 1 give the size of an address at byte 13 and the addresses from
    // byte 24 (0) or 28 (1); versions 2 and 3 at byte 9 and from byte 12. The end-of-file address
    // is the third: base address, free space or extension, end of file.
    const int version = head[8];
    size_t width = 0, at = 0;
    if (version == 0 || version == 1) width = head[13], at = version == 0 ? 24 : 28;
    else if (version == 2 || version == 3) width = head[9], at = 12;
    else throw InputError(path + ": HDF5 superblock version " + std::to_string(version) + " is not one HDF5 1.10 reads: a broken file");
    if (width != 4 && width != 8) throw InputError(path + ": its HDF5 superblock gives addresses of " + std::to_string(width) + " bytes: a broken file");
    if (got < at + 3 * width) throw InputError(path + ": the file ends inside its HDF5 superblock: a truncated file");
    auto address = [&](size_t i) {
        uint64_t value = 0;
        std::memcpy(&value, head + at + i * width, width);
        return value;
    };
    const uint64_t base = address(0), end = address(2);
    if (base > size || end > size - base)
        throw InputError(path + ": its HDF5 superblock says the file ends at byte " + std::to_string(base + end) + " but it has " +
                         std::to_string(size) + " bytes: a truncated file");
}

// ---------------------------------------------------------------------------------------------
// The tree, through VTK's own copy of the CGNS library's cgio layer.

std::string cgio_message() {
    char text[CGIO_MAX_ERROR_LENGTH + 1] = {};
    cgio_error_message(text);
    return text;
}

struct Node {
    double id = 0;
    std::string name, label, type;
    int ndim = 0;
    cgsize_t dims[CGIO_MAX_DIMENSIONS] = {};
    int64_t count() const {
        if (ndim <= 0) return 0;
        int64_t n = 1;
        for (int i = 0; i < ndim; ++i) n = dims[i] < 0 || (dims[i] > 0 && n > INT64_MAX / dims[i]) ? -1 : n * dims[i];
        return n;
    }
};

// Ids the walk opened, released when it leaves their node.
class Ids {
public:
    explicit Ids(int file) : file_(file) {}
    ~Ids() {
        for (double id : ids_) cgio_release_id(file_, id);
    }
    Ids(const Ids&) = delete;
    Ids& operator=(const Ids&) = delete;
    void add(double id) { ids_.push_back(id); }

private:
    int file_;
    std::vector<double> ids_;
};

struct Section {
    std::string name;
    int64_t start, end;
};

class Walk {
public:
    explicit Walk(const std::string& path) : path_(path) {
        if (cgio_open_file(path.c_str(), CGIO_MODE_READ, CGIO_FILE_NONE, &file_) != CG_OK) {
            file_ = -1;
            throw InputError(path + ": HDF5 cannot open it as a CGNS file (" + cgio_message() + "): a broken file");
        }
        int type = 0;
        if (cgio_get_file_type(file_, &type) != CG_OK || type != CGIO_FILE_HDF5) {
            cgio_close_file(file_);
            file_ = -1;
            throw InputError(path + ": not a CGNS/HDF5 file");
        }
    }
    ~Walk() {
        if (file_ >= 0) cgio_close_file(file_);
    }
    Walk(const Walk&) = delete;
    Walk& operator=(const Walk&) = delete;

    CgnsLayout run();

private:
    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw InputError(path_ + ": " + where + (where.empty() ? "" : ": ") + what);
    }

    Node node(double id, const std::string& where) const {
        Node n;
        n.id = id;
        char name[CGIO_MAX_NAME_LENGTH + 1] = {}, label[CGIO_MAX_LABEL_LENGTH + 1] = {}, type[CGIO_MAX_DATATYPE_LENGTH + 1] = {};
        if (cgio_get_name(file_, id, name) != CG_OK || cgio_get_label(file_, id, label) != CG_OK ||
            cgio_get_data_type(file_, id, type) != CG_OK || cgio_get_dimensions(file_, id, &n.ndim, n.dims) != CG_OK)
            fail(where, "a node cannot be read (" + cgio_message() + "): a broken file");
        if (n.ndim < 0 || n.ndim > CGIO_MAX_DIMENSIONS) fail(where, "a node has " + std::to_string(n.ndim) + " dimensions: a broken file");
        n.name = name;
        n.label = label;
        n.type = type;
        return n;
    }

    std::vector<Node> children(const Node& parent, const std::string& where, Ids& ids) const {
        int count = 0, got = 0;
        if (cgio_number_children(file_, parent.id, &count) != CG_OK || count < 0)
            fail(where, "its children cannot be listed (" + cgio_message() + "): a broken file");
        std::vector<double> list(size_t(count) + 1);
        if (count > 0 && (cgio_children_ids(file_, parent.id, 1, count, &got, list.data()) != CG_OK || got != count))
            fail(where, "its children cannot be listed (" + cgio_message() + "): a broken file");
        std::vector<Node> nodes;
        for (int i = 0; i < count; ++i) ids.add(list[size_t(i)]);
        for (int i = 0; i < count; ++i) nodes.push_back(node(list[size_t(i)], where));
        return nodes;
    }

    // A child found by name, as VTK's reader finds ElementRange and ElementConnectivity.
    bool child(const Node& parent, const char* name, const std::string& where, Ids& ids, Node& out) const {
        double id = 0;
        if (cgio_get_node_id(file_, parent.id, name, &id) != CG_OK) return false;
        ids.add(id);
        out = node(id, where);
        return true;
    }

    std::vector<int64_t> ints(const Node& n, const std::string& where, int64_t most) const {
        if (n.type != "I4" && n.type != "I8") fail(where, "'" + n.name + "' holds " + n.type + " data, not integers");
        const int64_t count = n.count();
        if (count < 0 || count > most)
            fail(where, "'" + n.name + "' holds " + std::to_string(count) + " values, more than the " + std::to_string(most) + " it may");
        std::vector<int64_t> values(static_cast<size_t>(count));
        if (count > 0 && cgio_read_all_data_type(file_, n.id, "I8", values.data()) != CG_OK)
            fail(where, "'" + n.name + "' cannot be read (" + cgio_message() + "): a broken file");
        return values;
    }

    std::vector<double> reals(const Node& n, const std::string& where) const {
        if (n.type != "R4" && n.type != "R8") fail(where, "'" + n.name + "' holds " + n.type + " data, not real numbers");
        const int64_t count = n.count();
        if (count < 0 || count > (int64_t(1) << 24)) fail(where, "'" + n.name + "' holds " + std::to_string(count) + " values, more than it may");
        std::vector<double> values(static_cast<size_t>(count));
        if (count > 0 && cgio_read_all_data_type(file_, n.id, "R8", values.data()) != CG_OK)
            fail(where, "'" + n.name + "' cannot be read (" + cgio_message() + "): a broken file");
        return values;
    }

    std::string text(const Node& n, const std::string& where) const {
        if (n.type != "C1") fail(where, "'" + n.name + "' holds " + n.type + " data, not text");
        const int64_t count = n.count();
        if (count < 0 || count > 65536) fail(where, "'" + n.name + "' holds " + std::to_string(count) + " characters, more than it may");
        std::string value(static_cast<size_t>(count), '\0');
        if (count > 0 && cgio_read_all_data_type(file_, n.id, "C1", value.data()) != CG_OK)
            fail(where, "'" + n.name + "' cannot be read (" + cgio_message() + "): a broken file");
        return value.substr(0, value.find('\0'));
    }

    // A family path "/Base/Family" needs its second part: VTK's reader drops the zone's record
    // without it, and then reads past the records it kept.
    void family_name(const Node& n, const std::string& where) const {
        std::string family = text(n, where);
        if (!family.empty() && family[0] == '/' && family.find('/', 1) == std::string::npos)
            fail(where, "the family path '" + family + "' names no family under its base");
    }

    // Rind (ghost) layers are not read: VTK's reader shifts the arrays by them.
    void no_rind(const Node& rind, const std::string& where) const {
        for (int64_t r : ints(rind, where, 6))
            if (r != 0) fail(where, "it has rind (ghost) layers; shellmarch reads zones without them");
    }

    void family(const Node& f, const std::string& where, int depth) const {
        if (depth > 8) fail(where, "families nest more than 8 deep");
        Ids ids(file_);
        for (const Node& c : children(f, where, ids))
            if (c.label == "Family_t") family(c, where + "/" + c.name, depth + 1);
    }

    std::vector<double> base_times(const Node& iter, const std::string& where) const;
    void zone_names(const Node& zone, const std::string& where) const;
    void solution(const Node& sol, const std::string& where, int64_t points, int64_t cells) const;
    void unstructured_zone(const Node& zone, const std::string& where, size_t steps) const;
    void section_values(const Node& conn, const std::string& where, int type, int64_t cells, int64_t points) const;

    std::string path_;
    int file_ = -1;
};

// The element types whose nodes VTK's reader maps onto a VTK cell of as many nodes.
int nodes_of(int type) {
    switch (type) {
        case CGNS_ENUMV(NODE): return 1;
        case CGNS_ENUMV(BAR_2): return 2;
        case CGNS_ENUMV(BAR_3): return 3;
        case CGNS_ENUMV(TRI_3): return 3;
        case CGNS_ENUMV(TRI_6): return 6;
        case CGNS_ENUMV(QUAD_4): return 4;
        case CGNS_ENUMV(QUAD_8): return 8;
        case CGNS_ENUMV(QUAD_9): return 9;
        case CGNS_ENUMV(TETRA_4): return 4;
        case CGNS_ENUMV(TETRA_10): return 10;
        case CGNS_ENUMV(PYRA_5): return 5;
        case CGNS_ENUMV(PENTA_6): return 6;
        case CGNS_ENUMV(PENTA_15): return 15;
        case CGNS_ENUMV(PENTA_18): return 18;
        case CGNS_ENUMV(HEXA_8): return 8;
        case CGNS_ENUMV(HEXA_20): return 20;
        case CGNS_ENUMV(HEXA_27): return 27;
        default: return 0;
    }
}

std::vector<double> Walk::base_times(const Node& iter, const std::string& where) const {
    if (iter.type != "I4") fail(where, "BaseIterativeData holds " + iter.type + " data; VTK's reader reads its number of steps as I4");
    std::vector<int64_t> n = ints(iter, where, 1);
    if (n.size() != 1 || n[0] < 1 || n[0] > 1000000) fail(where, "BaseIterativeData gives no number of steps between 1 and 1,000,000");
    const size_t steps = size_t(n[0]);
    std::vector<double> times, iterations;
    Ids ids(file_);
    for (const Node& c : children(iter, where, ids)) {
        if (c.label != "DataArray_t") continue;
        if (c.name == "TimeValues") {
            times = reals(c, where);
            if (times.size() != steps)
                fail(where, "TimeValues lists " + std::to_string(times.size()) + " times for " + std::to_string(steps) + " steps");
            for (size_t i = 0; i < times.size(); ++i)
                if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
                    fail(where, "TimeValues are not finite and increasing (time " + std::to_string(i) + ")");
        } else if (c.name == "IterationValues") {
            if (c.type != "I4") fail(where, "IterationValues holds " + c.type + " data; VTK's reader reads I4");
            std::vector<int64_t> values = ints(c, where, int64_t(steps) + 1);
            if (values.size() != steps) fail(where, "IterationValues does not list one value per step");
            iterations.assign(values.begin(), values.end());
        }
    }
    // Without TimeValues, VTK's reader takes the iteration numbers (0, 1, ... without them) for times.
    if (times.empty() && iterations.empty())
        for (size_t i = 0; i < steps; ++i) iterations.push_back(double(i));
    if (times.empty()) times = iterations;
    for (size_t i = 1; i < times.size(); ++i)
        if (!(times[i] > times[i - 1])) fail(where, "the steps' iteration numbers are not increasing");
    return times;
}

// What VTK's reader reads of every zone, in every base, as it lists the file.
void Walk::zone_names(const Node& zone, const std::string& where) const {
    Ids ids(file_);
    for (const Node& c : children(zone, where, ids)) {
        if (c.label == "FamilyName_t") family_name(c, where);
        if (c.label != "ZoneBC_t") continue;
        Ids bc_ids(file_);
        for (const Node& bc : children(c, where, bc_ids)) {
            if (bc.label != "BC_t") continue;
            Ids family_ids(file_);
            for (const Node& f : children(bc, where + "/" + bc.name, family_ids))
                if (f.label == "FamilyName_t") family_name(f, where + "/" + bc.name);
        }
    }
}

void Walk::solution(const Node& sol, const std::string& where, int64_t points, int64_t cells) const {
    Ids ids(file_);
    std::vector<Node> nodes = children(sol, where, ids);
    std::string location = "Vertex";
    for (const Node& c : nodes) {
        if (c.label == "GridLocation_t") location = text(c, where);
        if (c.label == "Rind_t") no_rind(c, where);
    }
    // Other locations VTK's reader skips, with a warning.
    const int64_t values = location == "Vertex" ? points : location == "CellCenter" ? cells : -1;
    // VTK joins NAMEX, NAMEY, NAMEZ (or NAME_x ...) into one vector; two names for one component
    // would leave another unset, which it reads all the same.
    std::map<std::string, std::set<int>> components;
    for (const Node& c : nodes) {
        if (c.label != "DataArray_t") continue;
        if (c.name.empty()) fail(where, "an array has no name");
        if (c.type != "R4" && c.type != "R8" && c.type != "I4" && c.type != "I8")
            fail(where, "array '" + c.name + "' holds " + c.type + " data; solutions are real or integer numbers");
        if (values >= 0 && (c.ndim != 1 || c.count() != values))
            fail(where, "array '" + c.name + "' holds " + std::to_string(c.count()) + " values but the zone has " + std::to_string(values) +
                            (location == "Vertex" ? " points" : " cells"));
        const char last = c.name.back();
        std::string stem = c.name.substr(0, c.name.size() - 1);
        int axis = last == 'X' ? 1 : last == 'Y' ? 2 : last == 'Z' ? 3 : 0;
        if (!axis && c.name.size() > 1 && c.name[c.name.size() - 2] == '_' && (last == 'x' || last == 'y' || last == 'z')) {
            axis = last - 'x' + 1;
            stem = c.name.substr(0, c.name.size() - 2);
        }
        if (axis && !components[stem].insert(axis).second)
            fail(where, "two arrays are component " + std::string(1, char('X' + axis - 1)) + " of '" + stem + "'");
    }
}

// Each node id of a section's connectivity, and for MIXED each element's type, read in blocks.
void Walk::section_values(const Node& conn, const std::string& where, int type, int64_t cells, int64_t points) const {
    const int64_t total = conn.count();
    const int fixed = nodes_of(type);
    if (type != CGNS_ENUMV(MIXED) && total != int64_t(fixed) * cells)
        fail(where, "ElementConnectivity holds " + std::to_string(total) + " node numbers but " + std::to_string(cells) + " cells of " +
                        std::to_string(fixed) + " nodes need " + std::to_string(int64_t(fixed) * cells));
    const int64_t block = int64_t(1) << 20;
    std::vector<int64_t> values;
    int64_t element = 0, left = 0;  // MIXED: the element being read, its nodes still to come
    for (int64_t from = 0; from < total; from += block) {
        const int64_t n = std::min(block, total - from);
        values.resize(size_t(n));
        if (cgio_read_block_data_type(file_, conn.id, from + 1, from + n, "I8", values.data()) != CG_OK)
            fail(where, "ElementConnectivity cannot be read (" + cgio_message() + "): a broken file");
        for (int64_t v : values) {
            if (type == CGNS_ENUMV(MIXED) && left == 0) {
                const int nodes = nodes_of(int(v));
                if (nodes == 0) fail(where, "MIXED element " + std::to_string(element + 1) + " has the type " + std::to_string(v) + ", which is not read");
                if (++element > cells) fail(where, "the MIXED section holds more than its " + std::to_string(cells) + " elements");
                left = nodes;
                continue;
            }
            if (v < 1 || v > points) fail(where, "node number " + std::to_string(v) + " is not one of the zone's " + std::to_string(points) + " points");
            if (left > 0) --left;
        }
    }
    if (type == CGNS_ENUMV(MIXED) && (element != cells || left != 0))
        fail(where, "the MIXED section's connectivity holds " + std::to_string(element) + " whole elements, not the " + std::to_string(cells) +
                        " its range gives");
}

void Walk::unstructured_zone(const Node& zone, const std::string& where, size_t steps) const {
    // Zone_t's data is its size: points, cells and boundary points for an unstructured zone.
    if (zone.ndim != 2 || zone.dims[0] != 1 || zone.dims[1] != 3) fail(where, "the zone's size is not the 3 numbers an unstructured zone has");
    std::vector<int64_t> size = ints(zone, where, 3);
    const int64_t points = size[0], cells = size[1];
    if (points < 1 || cells < 1) fail(where, "the zone has " + std::to_string(points) + " points and " + std::to_string(cells) + " cells");
    Ids ids(file_);
    std::vector<Node> nodes = children(zone, where, ids);
    const Node* coordinates = nullptr;
    std::vector<const Node*> sections, solutions;
    for (const Node& c : nodes) {
        if (c.label == "GridCoordinates_t" && !coordinates) coordinates = &c;
        if (c.label == "Elements_t") sections.push_back(&c);
        if (c.label == "FlowSolution_t") solutions.push_back(&c);
        if (c.label != "ZoneIterativeData_t") continue;
        Ids iter_ids(file_);
        for (const Node& p : children(c, where + "/" + c.name, iter_ids)) {
            if (p.label != "DataArray_t") continue;
            if (p.name == "GridCoordinatesPointers")
                fail(where, "its grid moves between steps (GridCoordinatesPointers); shellmarch draws one grid throughout");
            if (p.name.rfind("FlowSolution", 0) != 0 || p.name.size() < 8 || p.name.substr(p.name.size() - 8) != "Pointers") continue;
            if (p.type != "C1" || p.ndim != 2 || p.dims[0] != 32 || p.dims[1] < cgsize_t(steps))
                fail(where + "/" + c.name, p.name + " does not name a solution of 32 characters for each of the " + std::to_string(steps) +
                                               " steps");
        }
    }
    if (!coordinates) fail(where, "the zone has no GridCoordinates");
    {
        const std::string at = where + "/" + coordinates->name;
        Ids coord_ids(file_);
        std::set<std::string> seen;
        for (const Node& c : children(*coordinates, at, coord_ids)) {
            if (c.label == "Rind_t") no_rind(c, at);
            if (c.label != "DataArray_t") continue;
            if (c.name != "CoordinateX" && c.name != "CoordinateY" && c.name != "CoordinateZ")
                fail(at, "'" + c.name + "': shellmarch reads Cartesian coordinates, CoordinateX, CoordinateY and CoordinateZ");
            if (c.type != "R4" && c.type != "R8") fail(at, "'" + c.name + "' holds " + c.type + " data, not real numbers");
            if (c.ndim != 1 || c.count() != points)
                fail(at, "'" + c.name + "' holds " + std::to_string(c.count()) + " values but the zone has " + std::to_string(points) + " points");
            seen.insert(c.name);
        }
        if (seen.size() != 3) fail(at, "the zone's coordinates lack one of CoordinateX, CoordinateY and CoordinateZ");
    }
    std::vector<Section> core;
    for (const Node* s : sections) {
        const std::string at = where + "/" + s->name;
        if (s->type != "I4" || s->ndim != 1 || s->dims[0] != 2) fail(at, "the section's data is not its element type and boundary count (2 I4 numbers)");
        const int type = int(ints(*s, at, 2)[0]);
        if (type == CGNS_ENUMV(NGON_n) || type == CGNS_ENUMV(NFACE_n))
            fail(at, "the section's cells are polyhedra given by faces (NGON_n, NFACE_n), which shellmarch does not read yet");
        Ids section_ids(file_);
        Node range, conn;
        if (!child(*s, "ElementRange", at, section_ids, range)) fail(at, "the section has no ElementRange");
        std::vector<int64_t> r = ints(range, at, 2);
        if (r.size() != 2 || r[0] < 1 || r[1] < r[0]) fail(at, "its ElementRange is not two numbers from 1 up");
        if (!child(*s, "ElementConnectivity", at, section_ids, conn)) fail(at, "the section has no ElementConnectivity");
        if ((conn.type != "I4" && conn.type != "I8") || conn.ndim != 1) fail(at, "its ElementConnectivity is not a list of integers");
        if (r[0] > cells) continue;  // a boundary section: VTK's reader skips it
        if (type != CGNS_ENUMV(MIXED) && nodes_of(type) == 0)
            fail(at, "the section's element type (" + std::to_string(type) + ") is not one shellmarch reads");
        section_values(conn, at, type, r[1] - r[0] + 1, points);
        core.push_back({s->name, r[0], r[1]});
    }
    // VTK's reader numbers the cells of the sections that start within the zone's cells by
    // their ranges, in an array as long as their cells: they must tile 1 to the zone's count.
    std::sort(core.begin(), core.end(), [](const Section& a, const Section& b) { return a.start < b.start; });
    int64_t next = 1;
    for (const Section& s : core) {
        if (s.start != next)
            fail(where + "/" + s.name, "its cells start at " + std::to_string(s.start) + " where the zone's sections reach " + std::to_string(next - 1));
        next = s.end + 1;
    }
    if (next - 1 != cells)
        fail(where, "its sections hold cells 1 to " + std::to_string(next - 1) + " but the zone has " + std::to_string(cells) + " cells");
    for (const Node* s : solutions) solution(*s, where + "/" + s->name, points, cells);
}

CgnsLayout Walk::run() {
    Node root;
    if (cgio_get_root_id(file_, &root.id) != CG_OK) fail("", "HDF5 cannot read its root (" + cgio_message() + "): a broken file");
    Ids ids(file_);
    std::vector<Node> bases;
    for (Node& n : children(root, "/", ids))
        if (n.label == "CGNSBase_t") bases.push_back(n);
    if (bases.empty()) fail("", "an HDF5 file with no CGNSBase_t node: not a CGNS file");
    CgnsLayout layout;
    bool timed = false;
    for (const Node& base : bases) {
        const std::string where = "/" + base.name;
        if (base.type != "I4" || base.ndim != 1 || base.dims[0] != 2) fail(where, "the base's data is not its cell and physical dimensions");
        std::vector<int64_t> dims = ints(base, where, 2);
        if (dims[0] < 1 || dims[0] > 3 || dims[1] < dims[0] || dims[1] > 3)
            fail(where, "the base's cell and physical dimensions are " + std::to_string(dims[0]) + " and " + std::to_string(dims[1]));
        const bool volume = dims[0] == 3;
        if (!volume) layout.surface_bases.push_back(base.name);
        Ids base_ids(file_);
        std::vector<Node> nodes = children(base, where, base_ids);
        std::vector<double> steps{0.0};
        int iterative = 0;
        for (const Node& c : nodes) {
            if (c.label == "Family_t") family(c, where + "/" + c.name, 0);
            if (c.label == "BaseIterativeData_t") {
                if (++iterative > 1) fail(where, "the base has two BaseIterativeData nodes");
                steps = base_times(c, where + "/" + c.name);
            }
            if (c.label == "ReferenceState_t") {
                Ids ref_ids(file_);
                for (const Node& r : children(c, where + "/" + c.name, ref_ids))
                    if (r.label == "DataArray_t" && (r.type == "R4" || r.type == "R8")) reals(r, where + "/" + c.name);
            }
        }
        if (volume) {
            if (timed && steps != layout.times)
                fail(where, "the base has other times than the base before it; shellmarch reads one set of timesteps");
            layout.times = steps;
            timed = true;
        }
        for (const Node& zone : nodes) {
            if (zone.label != "Zone_t") continue;
            const std::string at = where + "/" + zone.name;
            zone_names(zone, at);
            // Every zone's solutions, as the reader lists the first zone's arrays.
            Ids zone_ids(file_);
            std::vector<Node> parts = children(zone, at, zone_ids);
            if (!volume) {
                for (const Node& s : parts)
                    if (s.label == "FlowSolution_t") solution(s, at + "/" + s.name, -1, -1);
                continue;
            }
            std::string type = "Structured";  // VTK's reader's choice where a zone gives none
            for (const Node& t : parts)
                if (t.label == "ZoneType_t") type = text(t, at);
            if (type == "Structured") fail("", "zone '" + zone.name + "' is structured; shellmarch reads unstructured zones");
            if (type != "Unstructured") fail("", "zone '" + zone.name + "' has the zone type '" + type + "'; shellmarch reads unstructured zones");
            unstructured_zone(zone, at, steps.size());
            ++layout.zones;
        }
    }
    if (!timed) fail("", "no base has cells of dimension 3: a surface or curve mesh, with no volume to render");
    return layout;
}

}  // namespace

CgnsLayout check_cgns(const std::string& path) {
    check_hdf5_head(path);
    Walk walk(path);
    return walk.run();
}

}  // namespace sm
