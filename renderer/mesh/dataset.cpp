#include "renderer/mesh/dataset.h"

#include "renderer/mesh/cells.h"
#include "renderer/mesh/derived_points.h"
#include "renderer/mesh/partition.h"
#include "renderer/mesh/progress.h"
#include "renderer/mesh/quadratic.h"
#include "renderer/mesh/vtk_io.h"

#include <vtkCellData.h>
#include <vtkCellDataToPointData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkGenericCell.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <set>

namespace sm {
namespace {

// Topological dimension of a VTK cell type, -1 for a type VTK does not know.
int cell_dimension(int type) {
    static std::map<int, int> known;
    auto it = known.find(type);
    if (it != known.end()) return it->second;
    vtkSmartPointer<vtkCell> cell;
    cell.TakeReference(vtkGenericCell::InstantiateCell(type));
    int dimension = (cell && (type == VTK_EMPTY_CELL || cell->GetCellType() == type)) ? cell->GetCellDimension() : -1;
    known[type] = dimension;
    return dimension;
}

// Whether a point is one the renderer can use: finite, and within 1e18 of zero, beyond which
// squared lengths overflow a float and the bounds become infinite.
bool usable_point(const double p[3]) {
    for (int k = 0; k < 3; ++k)
        if (!(std::abs(p[k]) <= 1e18)) return false;
    return true;
}

// Dataset::origin from one piece: the centre of its usable points' bounds, or zero where that is
// within 16 of its diagonals of zero (a float then holds its points to a millionth of its size),
// so that a mesh near zero keeps its points bit for bit however it is split into pieces; none if
// it has no usable point.
std::optional<glm::dvec3> piece_origin(vtkUnstructuredGrid* grid) {
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
        double p[3];
        grid->GetPoint(i, p);
        if (!usable_point(p)) continue;
        lo = glm::min(lo, glm::dvec3(p[0], p[1], p[2]));
        hi = glm::max(hi, glm::dvec3(p[0], p[1], p[2]));
    }
    if (!(lo.x <= hi.x)) return std::nullopt;
    glm::dvec3 centre = 0.5 * lo + 0.5 * hi;
    return glm::length(centre) <= 16.0 * glm::length(hi - lo) ? glm::dvec3(0.0) : centre;
}

// Cell i of the grid, if every point of it is usable: the cells convert_piece keeps (it tests
// the points it has already converted).
bool usable_cell(vtkUnstructuredGrid* grid, vtkIdType i) {
    vtkIdType n;
    const vtkIdType* ids;
    grid->GetCellPoints(i, n, ids);
    for (vtkIdType k = 0; k < n; ++k) {
        if (ids[k] < 0 || ids[k] >= grid->GetNumberOfPoints()) return true;  // convert_piece names it
        double p[3];
        grid->GetPoint(ids[k], p);
        if (!usable_point(p)) return false;
    }
    return true;
}

// The children of derived.cells[s], whose ids start at child_ids[at]: how many ids they have,
// and whether every piece point among them is usable.
template <class Usable>
bool children_usable(const DerivedPoints& derived, size_t s, uint64_t at, uint64_t& ids, Usable usable) {
    ids = 0;
    for (uint64_t j = derived.child_start[s]; j < derived.child_start[s + 1]; ++j) ids += SM_VERTEX_COUNT[derived.child_type[j]];
    for (uint64_t k = at; k < at + ids; ++k)
        if (derived.child_ids[k] < derived.first && !usable(derived.child_ids[k])) return false;
    return true;
}

// The piece as one cluster over all of its points, then its derived points, less the origin;
// cells in VTK order, voxels as hexahedra, polyhedra and serendipity cells as derived's
// children; cells with an unusable point are skipped.
Cluster convert_piece(const Piece& piece, uint index, glm::dvec3 origin, const DerivedPoints& derived, InputReport& report) {
    vtkUnstructuredGrid* grid = piece.grid;
    Cluster c;
    c.name = piece.name;
    c.piece = index;
    vtkIdType npoints = grid->GetNumberOfPoints();
    if (npoints > vtkIdType(std::numeric_limits<uint>::max()))
        throw InputError(piece.name + ": " + std::to_string(npoints) + " points; shellmarch takes up to 2^32 - 1 per piece");
    c.points.resize(size_t(npoints) + derived.size());
    std::vector<bool> usable(static_cast<size_t>(npoints));
    for (vtkIdType i = 0; i < npoints; ++i) {
        double p[3];
        grid->GetPoint(i, p);
        usable[size_t(i)] = usable_point(p);
        c.points[size_t(i)] = glm::vec3(glm::dvec3(p[0], p[1], p[2]) - origin);
    }
    // Summed in double from the file's coordinates, as the piece's own points are converted.
    for (size_t k = 0; k < derived.size(); ++k) {
        glm::dvec3 sum(0.0);
        for (uint64_t j = derived.start[k]; j < derived.start[k + 1]; ++j) {
            double p[3];
            grid->GetPoint(derived.term_point[j], p);
            sum += derived.term_weight[j] * glm::dvec3(p[0], p[1], p[2]);
        }
        c.points[size_t(npoints) + k] = glm::vec3(sum - origin);
    }
    report.derived_points += derived.size();
    uint64_t skipped = 0, unusable = 0;
    vtkIdType ncells = grid->GetNumberOfCells();
    size_t next = 0;   // the next of derived.cells
    uint64_t at = 0;   // where its children's ids start
    for (vtkIdType i = 0; i < ncells; ++i) {
        int vtk_type = grid->GetCellType(i);
        if (next < derived.cells.size() && derived.cells[next] == i) {
            uint64_t ids = 0;
            if (children_usable(derived, next, at, ids, [&](uint id) { return usable[id]; })) {
                for (uint64_t j = derived.child_start[next], k = at; j < derived.child_start[next + 1]; ++j) {
                    uint t = derived.child_type[j];
                    c.cells[t].insert(c.cells[t].end(), &derived.child_ids[k], &derived.child_ids[k] + SM_VERTEX_COUNT[t]);
                    k += SM_VERTEX_COUNT[t];
                    if (vtk_type == VTK_POLYHEDRON) ++report.polyhedron_cells[t];
                }
                ++(vtk_type == VTK_POLYHEDRON ? report.polyhedra : report.quadratic_cells);
            } else {
                ++unusable;
            }
            ++next;
            at += ids;
            continue;
        }
        const QuadraticCut* cut = quadratic_cut(vtk_type);
        uint type;
        switch (vtk_type) {
            case VTK_TETRA: type = SM_TET; break;
            case VTK_PYRAMID: type = SM_PYR; break;
            case VTK_WEDGE: type = SM_WED; break;
            case VTK_VOXEL:
            case VTK_HEXAHEDRON: type = SM_HEX; break;
            default: {
                if (cut) {
                    type = cut->types[0];
                    break;
                }
                int dimension = cell_dimension(vtk_type);
                if (dimension >= 0 && dimension < 3) {
                    ++skipped;
                    continue;
                }
                throw InputError(piece.name + ": cell " + std::to_string(i) + " is a " + cell_type_name(vtk_type) +
                                 "; shellmarch renders tetrahedra, pyramids, wedges, hexahedra, voxels, polyhedra, and "
                                 "quadratic tetrahedra (10 nodes), hexahedra (20, 24 and 27 nodes), wedges (15 and 18) and "
                                 "pyramids (13)");
            }
        }
        vtkIdType n;
        const vtkIdType* ids;
        grid->GetCellPoints(i, n, ids);
        if (n != vtkIdType(cut ? cut->nodes : SM_VERTEX_COUNT[type]))
            throw InputError(piece.name + ": cell " + std::to_string(i) + " is a " + cell_type_name(vtk_type) + " with " +
                             std::to_string(n) + " points");
        uint v[27];
        for (vtkIdType k = 0; k < n; ++k) {
            if (ids[k] < 0 || ids[k] >= npoints)
                throw InputError(piece.name + ": cell " + std::to_string(i) + " refers to point " + std::to_string(ids[k]) +
                                 " but the piece has " + std::to_string(npoints) + " points");
            v[k] = uint(ids[k]);
        }
        if (!std::all_of(v, v + n, [&](uint id) { return usable[id]; })) {
            ++unusable;
            continue;
        }
        if (cut) {
            for (size_t j = 0; j < cut->children.size(); ++j)
                for (uint k = 0; k < SM_VERTEX_COUNT[cut->types[j]]; ++k) c.cells[cut->types[j]].push_back(v[cut->children[j][k]]);
            ++report.quadratic_cells;
            continue;
        }
        if (vtk_type == VTK_VOXEL) {
            std::swap(v[2], v[3]);
            std::swap(v[6], v[7]);
        }
        c.cells[type].insert(c.cells[type].end(), v, v + n);
    }
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) {
        if (c.cell_count(t) > SM_MAX_ELEMENT_INDEX + 1)
            throw InputError(piece.name + ": too many cells of one type for a 30-bit element index");
    }
    if (skipped > 0)
        Progress::warn(piece.name + ": skipped " + std::to_string(skipped) + " 0-D, 1-D or 2-D cells (shellmarch renders volume cells)");
    if (unusable > 0)
        Progress::warn(piece.name + ": skipped " + std::to_string(unusable) +
                       " cells that use a point with a NaN, infinite or huge (beyond 1e18) coordinate");
    report.skipped_cells += skipped;
    return c;
}

// A mesh very large or very small: the float ray math (queries, left tests, t = k dt) loses its
// cells there, and images come out blank. Points are relative to the origin, so only the size counts.
void warn_about_units(const std::string& path, const std::vector<Cluster>& clusters) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const Cluster& c : clusters)
        for (glm::vec3 p : c.points) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    if (!(lo.x <= hi.x)) return;
    float across = glm::length(hi - lo);
    if (across > 1e13f || across < 1e-12f) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "the mesh is %.3g across; beyond 1e13 or below 1e-12 the float ray math loses cells and images "
                      "may be blank: rescale the mesh",
                      double(across));
        Progress::warn(path + ": " + text);
    }
}

uint64_t count_duplicate_points(const std::vector<glm::vec3>& points) {
    std::vector<uint> order(points.size());
    std::iota(order.begin(), order.end(), 0u);
    auto less = [&](uint a, uint b) {
        const glm::vec3 &p = points[a], &q = points[b];
        return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
    };
    std::sort(order.begin(), order.end(), less);
    uint64_t duplicates = 0;
    for (size_t i = 1; i < order.size(); ++i) duplicates += points[order[i]] == points[order[i - 1]];
    return duplicates;
}

// Cluster ids from a cell array: one cluster per distinct value, in increasing order of value.
std::vector<uint> labels_from_array(const Piece& piece, const DerivedPoints& derived, const std::string& name, uint& count) {
    vtkCellData* cd = piece.grid->GetCellData();
    vtkDataArray* array = cd->GetArray(name.c_str());
    if (!array) {
        std::string names;
        for (int i = 0; i < cd->GetNumberOfArrays(); ++i)
            names += std::string(i ? ", " : "") + (cd->GetArrayName(i) ? cd->GetArrayName(i) : "?");
        throw InputError(piece.name + ": no cell array '" + name + "' to take clusters from (cell arrays: " +
                         (names.empty() ? "none" : names) + ")");
    }
    // Labels follow the cells as convert_piece stores them: by type, then in file order.
    std::array<std::vector<double>, SM_ELEMENT_TYPES> by_type;
    size_t special = 0;  // as convert_piece walks derived's cells
    uint64_t at = 0;
    for (vtkIdType i = 0; i < piece.grid->GetNumberOfCells(); ++i) {
        int t = piece.grid->GetCellType(i);
        bool derived_cell = special < derived.cells.size() && derived.cells[special] == i;
        uint64_t ids = 0;
        bool usable = derived_cell ? children_usable(derived, special, at, ids,
                                                     [&](uint id) {
                                                         double p[3];
                                                         piece.grid->GetPoint(id, p);
                                                         return usable_point(p);
                                                     })
                                   : usable_cell(piece.grid, i);
        at += ids;
        special += derived_cell;
        if (!usable) continue;
        double value = array->GetComponent(i, 0);
        // A NaN would break the ordering of the ids below, and every cell would land in one cluster.
        if (!std::isfinite(value))
            throw InputError(piece.name + ": cell " + std::to_string(i) + " has the value " + std::to_string(value) + " in '" + name +
                             "'; cluster ids must be finite numbers");
        if (t == VTK_TETRA) by_type[SM_TET].push_back(value);
        else if (t == VTK_PYRAMID) by_type[SM_PYR].push_back(value);
        else if (t == VTK_WEDGE) by_type[SM_WED].push_back(value);
        else if (t == VTK_HEXAHEDRON || t == VTK_VOXEL) by_type[SM_HEX].push_back(value);
        else if (const QuadraticCut* cut = quadratic_cut(t))
            for (uint8_t type : cut->types) by_type[type].push_back(value);
        else if (derived_cell)
            for (uint64_t j = derived.child_start[special - 1]; j < derived.child_start[special]; ++j)
                by_type[derived.child_type[j]].push_back(value);
    }
    std::map<double, uint> ids;
    for (const auto& values : by_type)
        for (double v : values) ids.emplace(v, 0u);
    uint next = 0;
    for (auto& [value, id] : ids) id = next++;
    count = next;
    std::vector<uint> labels;
    for (const auto& values : by_type)
        for (double v : values) labels.push_back(ids[v]);
    return labels;
}

bool offered(const char* name) {
    // VTK's bookkeeping arrays are not fields.
    return name && *name && std::string(name).rfind("vtk", 0) != 0;
}

void add_arrays(vtkFieldData* data, FieldSource source, std::vector<Field>& fields) {
    for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
        vtkDataArray* a = data->GetArray(i);
        if (!a || !offered(a->GetName())) continue;
        Field f;
        f.array = a->GetName();
        f.name = f.array;
        f.source = source;
        f.components = a->GetNumberOfComponents();
        fields.push_back(f);
    }
}

// The fields of one piece. A cell array whose name a point array has is offered as "NAME (cell)".
std::vector<Field> piece_fields(const Piece& piece) {
    std::vector<Field> fields;
    add_arrays(piece.grid->GetPointData(), FieldSource::Point, fields);
    std::vector<Field> cell_fields;
    add_arrays(piece.grid->GetCellData(), FieldSource::Cell, cell_fields);
    for (Field& f : cell_fields) {
        bool taken = std::any_of(fields.begin(), fields.end(), [&](const Field& g) { return g.name == f.name; });
        if (taken) f.name += " (cell)";
        fields.push_back(f);
    }
    return fields;
}

// Drops, with a warning, the fields that the piece lacks.
void keep_common(std::vector<Field>& fields, const Piece& piece) {
    fields.erase(std::remove_if(fields.begin(), fields.end(),
                                [&](const Field& f) {
                                    vtkFieldData* data = f.source == FieldSource::Point
                                                             ? static_cast<vtkFieldData*>(piece.grid->GetPointData())
                                                             : static_cast<vtkFieldData*>(piece.grid->GetCellData());
                                    vtkDataArray* a = data->GetArray(f.array.c_str());
                                    if (a && a->GetNumberOfComponents() == f.components) return false;
                                    Progress::warn(piece.name + " has no " + std::to_string(f.components) + "-component array '" +
                                                   f.array + "': field '" + f.name + "' is not offered");
                                    return true;
                                }),
                 fields.end());
}

// The fields every piece that was read has.
std::vector<Field> list_fields(const std::vector<Piece>& pieces) {
    std::vector<Field> fields;
    bool first = true;
    for (const Piece& p : pieces) {
        if (!p.grid) continue;
        if (first) fields = piece_fields(p);
        else keep_common(fields, p);
        first = false;
    }
    return fields;
}

// A field's values at every point of a piece: vectors as magnitudes, cell data averaged to the
// points the way ParaView's Cell Data to Point Data filter does; then the derived points' values,
// each the weighted sum of those values. For a vector that sums magnitudes, not vectors: the
// piece's own points render their magnitude, and a derived point then takes its value from them
// as the cell's interpolation would (a polyhedron's centre the mean of its points', a hex20's
// face centre what its shape functions make of them).
std::vector<double> piece_values(const Piece& piece, const Field& field, const DerivedPoints& derived) {
    vtkSmartPointer<vtkDataArray> array;
    if (field.source == FieldSource::Point) {
        array = piece.grid->GetPointData()->GetArray(field.array.c_str());
    } else {
        auto filter = vtkSmartPointer<vtkCellDataToPointData>::New();
        filter->SetInputData(piece.grid);
        filter->ProcessAllArraysOff();
        filter->AddCellDataArray(field.array.c_str());
        filter->Update();
        array = filter->GetOutput()->GetPointData()->GetArray(field.array.c_str());
    }
    if (!array || array->GetNumberOfComponents() != field.components)
        throw InputError(piece.name + ": no " + std::to_string(field.components) + "-component array '" + field.array + "'");
    vtkIdType n = array->GetNumberOfTuples();
    std::vector<double> values(static_cast<size_t>(n));
    for (vtkIdType i = 0; i < n; ++i) {
        double sum = 0.0;
        for (int k = 0; k < field.components; ++k) {
            double c = array->GetComponent(i, k);
            sum += c * c;
        }
        values[size_t(i)] = field.components == 1 ? array->GetComponent(i, 0) : std::sqrt(sum);
    }
    if (derived.size() > 0 && values.size() != derived.first)
        throw InputError(piece.name + ": array '" + field.array + "' has " + std::to_string(values.size()) + " values for " +
                         std::to_string(derived.first) + " points");
    append_derived_values(derived, values);
    return values;
}

// What must not change from one timestep to the next: the cells, and the points, since a
// session draws every timestep on the first one's geometry.
struct Shape {
    vtkIdType points, cells;
    uint64_t hash;         // of the cells
    uint64_t points_hash;  // of the coordinates
    bool operator==(const Shape& o) const { return points == o.points && cells == o.cells && hash == o.hash; }
};

Shape shape_of(vtkUnstructuredGrid* grid) {
    auto fnv = [](uint64_t& h, uint64_t x) { h = (h ^ x) * 1099511628211ull; };
    uint64_t h = 1469598103934665603ull;  // FNV-1a over cell types and point ids
    for (vtkIdType i = 0; i < grid->GetNumberOfCells(); ++i) {
        fnv(h, uint64_t(grid->GetCellType(i)));
        vtkIdType n;
        const vtkIdType* ids;
        grid->GetCellPoints(i, n, ids);
        for (vtkIdType k = 0; k < n; ++k) fnv(h, uint64_t(ids[k]));
    }
    // The polyhedra's faces, which their derived points follow: the stream whole, as it is stored.
    if (vtkIdTypeArray* faces = grid->GetFaces())
        for (vtkIdType k = 0; k < faces->GetNumberOfValues(); ++k) fnv(h, uint64_t(faces->GetValue(k)));
    uint64_t hp = 1469598103934665603ull;
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
        double p[3];
        grid->GetPoint(i, p);
        for (double x : p) {
            uint64_t bits;
            std::memcpy(&bits, &x, sizeof bits);
            fnv(hp, bits);
        }
    }
    return {grid->GetNumberOfPoints(), grid->GetNumberOfCells(), h, hp};
}

const Field& find_field(const std::string& path, const std::vector<Field>& fields, const std::string& name) {
    auto it = std::find_if(fields.begin(), fields.end(), [&](const Field& f) { return f.name == name; });
    if (it != fields.end()) return *it;
    std::string names;
    for (const Field& f : fields) names += (names.empty() ? "" : ", ") + f.name;
    throw InputError(path + ": no field '" + name + "' (fields: " + (names.empty() ? "none" : names) + ")");
}

// Per cluster point, from per piece point.
std::vector<std::vector<double>> gather(const std::vector<Cluster>& clusters, const std::vector<std::vector<double>>& per_piece) {
    std::vector<std::vector<double>> values;
    for (const Cluster& c : clusters) {
        const std::vector<double>& source = per_piece[c.piece];
        std::vector<double> v(c.piece_points.size());
        for (size_t k = 0; k < v.size(); ++k) v[k] = source[c.piece_points[k]];
        values.push_back(std::move(v));
    }
    return values;
}

// The clusters a piece is cut into: one, one per value of the cluster array, or METIS's parts.
std::vector<Cluster> cut_piece(const Piece& piece, uint index, glm::dvec3 origin, const DerivedPoints& derived,
                               const LoadOptions& options, InputReport& report) {
    Cluster whole = convert_piece(piece, index, origin, derived, report);
    report.duplicate_points += count_duplicate_points(whole.points);
    std::vector<uint> labels;
    uint parts = 1;
    if (!options.cluster_array.empty()) {
        labels = labels_from_array(piece, derived, options.cluster_array, parts);
    } else if (options.partition > 1) {
        parts = uint(options.partition);
        labels = metis_labels(whole, parts);
    } else {
        labels.assign(whole.cell_count(), 0u);
    }
    if (whole.cell_count() == 0) Progress::warn(piece.name + " has no volume cells");
    std::vector<Cluster> clusters = split_cluster(whole, labels, parts);
    for (Cluster& c : clusters) canonicalize_cells(c);
    return clusters;
}

// The field and timestep LoadOptions::values_* ask for exist; returns the field's name.
std::string check_values_request(const std::string& path, const std::vector<Field>& fields, size_t timesteps,
                                 const LoadOptions& options) {
    if (fields.empty()) throw InputError(path + ": has no point or cell field to render");
    std::string name = options.values_field.empty() ? fields.front().name : options.values_field;
    find_field(path, fields, name);
    if (size_t(options.values_timestep) >= timesteps)
        throw InputError(path + ": no timestep " + std::to_string(options.values_timestep) + " (it has " +
                         std::to_string(timesteps) + ", numbered from 0)");
    return name;
}

void check_cluster_options(const LoadOptions& options) {
    if (!options.cluster_array.empty() && options.partition > 1)
        throw InputError("--cluster-array and --partition both choose the clusters; give one of them");
    if (options.keep.size() != options.cluster_pieces.size())
        throw std::logic_error("LoadOptions: keep and cluster_pieces must come from the same survey");
}

template <class T>
void put(std::vector<uint8_t>& out, const T* data, uint64_t n) {
    const auto* bytes = reinterpret_cast<const uint8_t*>(&n);
    out.insert(out.end(), bytes, bytes + sizeof n);
    bytes = reinterpret_cast<const uint8_t*>(data);
    out.insert(out.end(), bytes, bytes + n * sizeof(T));
}

template <class T>
void get(const std::vector<uint8_t>& in, size_t& at, std::vector<T>& v) {
    uint64_t n = 0;
    if (in.size() - at < sizeof n) throw std::runtime_error("a serialized cluster ends early");
    std::memcpy(&n, in.data() + at, sizeof n);
    at += sizeof n;
    if (n > (in.size() - at) / sizeof(T)) throw std::runtime_error("a serialized cluster ends early");
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), in.data() + at, n * sizeof(T));  // an empty vector's data() may be null
    at += n * sizeof(T);
}

}  // namespace

std::vector<uint8_t> serialize_cluster(const Cluster& c, const std::vector<double>& values) {
    std::vector<uint8_t> out;
    put(out, c.name.data(), c.name.size());
    put(out, &c.piece, 1);
    put(out, c.points.data(), c.points.size());
    for (const std::vector<uint>& cells : c.cells) put(out, cells.data(), cells.size());
    put(out, c.piece_points.data(), c.piece_points.size());
    put(out, values.data(), values.size());
    return out;
}

void deserialize_cluster(const std::vector<uint8_t>& bytes, Cluster& c, std::vector<double>& values) {
    size_t at = 0;
    std::vector<char> name;
    std::vector<uint> piece;
    get(bytes, at, name);
    get(bytes, at, piece);
    get(bytes, at, c.points);
    for (std::vector<uint>& cells : c.cells) get(bytes, at, cells);
    get(bytes, at, c.piece_points);
    get(bytes, at, values);
    bool whole_cells = true;
    for (uint t = 0; t < SM_ELEMENT_TYPES; ++t) whole_cells = whole_cells && c.cells[t].size() % SM_VERTEX_COUNT[t] == 0;
    if (piece.size() != 1 || at != bytes.size() || values.size() != c.points.size() || c.piece_points.size() != c.points.size() ||
        !whole_cells)
        throw std::runtime_error("malformed serialized cluster");
    c.name.assign(name.begin(), name.end());
    c.piece = piece[0];
}

ClusterSurvey survey_clusters(const std::string& path, const LoadOptions& options, Progress& progress) {
    check_cluster_options(options);
    Series series = open_series(path, options.foam_case);
    ClusterSurvey survey;
    survey.lo = glm::vec3(INFINITY);
    survey.hi = glm::vec3(-INFINITY);
    InputReport report;
    std::vector<Field> fields;
    std::optional<glm::dvec3> origin;
    visit_step(series, 0, progress, {}, [&](size_t i, Piece& piece) {
        if (i == 0) fields = piece_fields(piece);
        else keep_common(fields, piece);
        progress.stage("surveying " + piece.name);
        if (!origin) origin = piece_origin(piece.grid);
        DerivedPoints derived = derive_points(piece.grid, piece.name);
        for (const Cluster& c : cut_piece(piece, uint(i), origin.value_or(glm::dvec3(0.0)), derived, options, report)) {
            survey.piece.push_back(uint(i));
            survey.cells.push_back(c.cell_count());
            for (const glm::vec3& p : c.points) {
                survey.lo = glm::min(survey.lo, p);
                survey.hi = glm::max(survey.hi, p);
            }
        }
        progress.done();
    });
    if (!options.field.empty()) fields = {find_field(path, fields, options.field)};
    survey.fields = fields;
    survey.times = series.times;
    survey.origin = origin.value_or(glm::dvec3(0.0));
    if (options.values_timestep >= 0) survey.values_field = check_values_request(path, fields, series.times.size(), options);
    if (survey.piece.empty()) throw InputError(path + ": no volume cells (tetrahedra, pyramids, wedges or hexahedra)");
    return survey;
}

Dataset load_dataset(const std::string& path, const LoadOptions& options, Progress& progress) {
    check_cluster_options(options);
    Series series = open_series(path, options.foam_case);
    // With a survey's keep list, only the pieces that hold a kept cluster are read.
    std::vector<bool> wanted;
    if (!options.keep.empty()) {
        for (size_t c = 0; c < options.keep.size(); ++c) {
            uint piece = options.cluster_pieces[c];
            if (wanted.size() <= piece) wanted.resize(piece + 1, false);
            if (options.keep[c]) wanted[piece] = true;
        }
    }
    std::vector<Piece> first = read_step(series, 0, progress, wanted);

    Dataset ds;
    ds.path = path;
    ds.times = series.times;
    ds.piece_count = uint(first.size());
    if (!options.keep.empty() && !options.origin) throw std::logic_error("LoadOptions: a part needs the survey's origin");
    for (size_t i = 0; i < first.size() && !options.origin; ++i) {
        std::optional<glm::dvec3> o = first[i].grid ? piece_origin(first[i].grid) : std::nullopt;
        if (o) {
            ds.origin = *o;
            break;
        }
    }
    if (options.origin) ds.origin = *options.origin;
    std::vector<Shape> shapes(first.size());
    std::vector<DerivedPoints>& derived = ds.derived;  // per piece, for every timestep's values
    derived.resize(first.size());
    size_t next_cluster = 0;  // the survey's number of this piece's first cluster
    for (uint i = 0; i < first.size(); ++i) {
        size_t expected = size_t(std::count(options.cluster_pieces.begin(), options.cluster_pieces.end(), i));
        if (!first[i].grid) {
            next_cluster += expected;
            continue;
        }
        progress.stage("preparing " + first[i].name);
        shapes[i] = shape_of(first[i].grid);
        derived[i] = derive_points(first[i].grid, first[i].name);
        std::vector<Cluster> clusters = cut_piece(first[i], i, ds.origin, derived[i], options, ds.report);
        if (!options.keep.empty() && clusters.size() != expected)
            throw std::runtime_error(first[i].name + ": cut into " + std::to_string(clusters.size()) +
                                     " clusters, but the survey found " + std::to_string(expected));
        for (Cluster& c : clusters) {
            if (options.keep.empty() || options.keep[next_cluster]) ds.clusters.push_back(std::move(c));
            ++next_cluster;
        }
    }
    progress.done();
    if (ds.clusters.empty()) throw InputError(path + ": no volume cells (tetrahedra, pyramids, wedges or hexahedra)");

    ds.fields = list_fields(first);
    if (!options.field.empty()) ds.fields = {find_field(path, ds.fields, options.field)};
    if (options.values_timestep >= 0) ds.values_field = check_values_request(path, ds.fields, ds.times.size(), options);

    for (Field& f : ds.fields) {
        f.range[0] = std::numeric_limits<double>::infinity();
        f.range[1] = -std::numeric_limits<double>::infinity();
    }
    for (size_t step = 0; step < ds.times.size(); ++step) {
        std::vector<Piece> pieces = step == 0 ? first : read_step(series, step, progress, wanted);
        if (step > 0) {
            if (pieces.size() != first.size())
                throw InputError(path + ": timestep " + std::to_string(step) + " has " + std::to_string(pieces.size()) +
                                 " pieces but timestep 0 has " + std::to_string(first.size()) +
                                 "; every timestep must have the same topology");
            for (size_t i = 0; i < pieces.size(); ++i) {
                if (!pieces[i].grid) continue;
                Shape s = shape_of(pieces[i].grid);
                if (!(s == shapes[i]))
                    throw InputError(path + ": timestep " + std::to_string(step) + " (" + pieces[i].name + ": " +
                                     std::to_string(s.points) + " points, " + std::to_string(s.cells) +
                                     " cells) does not have the topology of timestep 0 (" + std::to_string(shapes[i].points) +
                                     " points, " + std::to_string(shapes[i].cells) + " cells); every timestep must have the same topology");
                if (s.points_hash != shapes[i].points_hash)
                    throw InputError(path + ": timestep " + std::to_string(step) + " (" + pieces[i].name +
                                     ") moves the points of timestep 0; shellmarch draws every timestep on the first one's "
                                     "points, so it takes only series whose points stay where they are");
            }
        }
        progress.stage("field ranges, timestep " + std::to_string(step + 1) + " of " + std::to_string(ds.times.size()));
        for (Field& f : ds.fields) {
            // The scan reads every value anyway: keep the ones asked for instead of reading again.
            bool keep = long(step) == options.values_timestep && f.name == ds.values_field;
            std::vector<std::vector<double>> kept;
            for (size_t i = 0; i < pieces.size(); ++i) {
                if (!pieces[i].grid) {
                    if (keep) kept.emplace_back();
                    continue;
                }
                std::vector<double> values = piece_values(pieces[i], f, derived[i]);
                // The range takes in the derived points' values (a serendipity face centre's can lie
                // beyond its nodes'); the count of values that are not finite is the file's own.
                const size_t own = derived[i].size() > 0 ? derived[i].first : values.size();
                for (size_t k = 0; k < values.size(); ++k) {
                    double v = values[k];
                    if (!std::isfinite(v)) {
                        f.non_finite += k < own;
                        continue;
                    }
                    f.range[0] = std::min(f.range[0], v);
                    f.range[1] = std::max(f.range[1], v);
                }
                if (keep) kept.push_back(std::move(values));
            }
            if (keep) ds.values = gather(ds.clusters, kept);
        }
        progress.update(double(step + 1) / double(ds.times.size()));
    }
    progress.done();
    if (options.keep.empty()) warn_about_units(path, ds.clusters);
    for (Field& f : ds.fields) {
        if (f.range[0] > f.range[1]) f.range[0] = f.range[1] = 0.0;  // no finite value at all
        // Said once, by the process that reads the whole mesh (info, or render on one rank).
        if (f.non_finite > 0 && options.keep.empty())
            Progress::warn(path + ": field '" + f.name + "' has " + std::to_string(f.non_finite) +
                           " values that are NaN or infinite; they are left out of its range and render transparent");
    }
    return ds;
}

TimestepSource timestep_source(Dataset& ds, const LoadOptions& options, std::vector<Cluster>& clusters) {
    TimestepSource source;
    source.path = ds.path;
    source.series = std::make_shared<const Series>(open_series(ds.path, options.foam_case));
    source.fields = ds.fields;
    source.derived = std::move(ds.derived);
    for (Cluster& c : clusters) {
        if (source.wanted.size() <= c.piece) source.wanted.resize(c.piece + 1, false);
        source.wanted[c.piece] = true;
        source.piece.push_back(c.piece);
        source.piece_points.push_back(std::move(c.piece_points));
        c.piece_points.clear();
    }
    return source;
}

std::vector<std::vector<double>> read_values(const TimestepSource& source, const std::string& field, size_t step) {
    if (source.piece.empty()) return {};
    const Field& f = find_field(source.path, source.fields, field);
    if (step >= source.series->times.size())
        throw InputError(source.path + ": no timestep " + std::to_string(step) + " (it has " +
                         std::to_string(source.series->times.size()) + ")");
    Progress quiet(false);
    std::vector<std::vector<double>> per_piece(source.wanted.size());
    visit_step(*source.series, step, quiet, source.wanted, [&](size_t i, Piece& piece) {
        if (i < per_piece.size() && piece.grid) per_piece[i] = piece_values(piece, f, source.derived.at(i));
    });
    std::vector<std::vector<double>> values;
    for (size_t c = 0; c < source.piece.size(); ++c) {
        const std::vector<double>& from = per_piece[source.piece[c]];
        std::vector<double> v(source.piece_points[c].size());
        for (size_t k = 0; k < v.size(); ++k) {
            uint at = source.piece_points[c][k];
            if (at >= from.size()) throw InputError(source.path + ": timestep " + std::to_string(step) + " has fewer points than timestep 0");
            v[k] = from[at];
        }
        values.push_back(std::move(v));
    }
    return values;
}

}  // namespace sm
