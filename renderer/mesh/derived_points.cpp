#include "renderer/mesh/derived_points.h"

#include "core/errors.h"
#include "renderer/mesh/quadratic.h"
#include "shaders/shared/elements.h"

#include <glm/ext/vector_double3.hpp>
#include <glm/geometric.hpp>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkIdTypeArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <array>
#include <limits>
#include <unordered_map>
#include <utility>

namespace sm {
namespace {

using Terms = std::vector<std::pair<uint32_t, double>>;  // (piece point, weight)

// What a shared point is the centre of, ahead of its terms' sorted ids in its key: a polygon's
// centre and a serendipity face's centre over the same vertices are different points.
enum Kind : uint32_t { polygon_centre = 0xFFFFFFF0u, serendipity_face };

struct KeyHash {
    size_t operator()(const std::vector<uint32_t>& key) const {
        uint64_t h = 1469598103934665603ull;  // FNV-1a
        for (uint32_t x : key) h = (h ^ x) * 1099511628211ull;
        return size_t(h);
    }
};

class Builder {
  public:
    Builder(vtkUnstructuredGrid* grid, const std::string& name) : grid_(grid), name_(name) {
        d.first = uint32_t(grid->GetNumberOfPoints());
    }

    void polyhedron(vtkIdType cell);
    void serendipity(vtkIdType cell, const Completion& completion);

    DerivedPoints d;

  private:
    [[noreturn]] void refuse(vtkIdType cell, const std::string& what) const {
        throw InputError(name_ + ": cell " + std::to_string(cell) + " is a " + cell_type_name(grid_->GetCellType(cell)) + " " + what);
    }

    uint32_t point_id(vtkIdType cell, vtkIdType id) const {
        if (id < 0 || id >= vtkIdType(d.first))
            throw InputError(name_ + ": cell " + std::to_string(cell) + " refers to point " + std::to_string(id) + " but the piece has " +
                             std::to_string(d.first) + " points");
        return uint32_t(id);
    }

    glm::dvec3 position(uint32_t id) const {
        double p[3];
        grid_->GetPoint(id, p);
        return {p[0], p[1], p[2]};
    }

    // A new derived point; its id in the piece.
    uint32_t add(const Terms& terms) {
        if (uint64_t(d.first) + d.size() >= std::numeric_limits<uint32_t>::max())
            throw InputError(name_ + ": more than 2^32 - 1 points with the centres of its polyhedra and quadratic cells");
        for (const auto& [id, w] : terms) {
            d.term_point.push_back(id);
            d.term_weight.push_back(w);
        }
        d.start.push_back(d.term_point.size());
        return uint32_t(d.first + d.size() - 1);
    }

    // The derived point that every cell with this face shares: made by the first.
    uint32_t shared(Kind kind, const Terms& terms) {
        key_.assign(1, kind);
        for (const auto& t : terms) key_.push_back(t.first);
        std::sort(key_.begin() + 1, key_.end());
        auto [it, made] = faces_.try_emplace(key_, 0u);
        if (made) it->second = add(terms);
        return it->second;
    }

    void child(uint type, const uint32_t* ids) {
        d.child_type.push_back(uint8_t(type));
        d.child_ids.insert(d.child_ids.end(), ids, ids + SM_VERTEX_COUNT[type]);
    }

    void end_cell(vtkIdType cell) {
        d.cells.push_back(cell);
        d.child_start.push_back(d.child_type.size());
    }

    vtkUnstructuredGrid* grid_;
    const std::string& name_;
    std::unordered_map<std::vector<uint32_t>, uint32_t, KeyHash> faces_;
    std::vector<uint32_t> key_;
    std::vector<std::vector<uint32_t>> polygons_;
};

void Builder::polyhedron(vtkIdType cell) {
    // The face stream read with its bounds checked: a file can claim any counts.
    vtkIdTypeArray* stream = grid_->GetFaces();
    vtkIdTypeArray* locations = grid_->GetFaceLocations();
    if (!stream || !locations || locations->GetNumberOfValues() <= cell) refuse(cell, "without faces");
    const vtkIdType end = stream->GetNumberOfValues(), *s = stream->GetPointer(0);
    vtkIdType at = locations->GetValue(cell);
    if (at < 0 || at >= end || s[at] < 1 || s[at] > end - at) refuse(cell, "whose face stream is not one");
    const vtkIdType nfaces = s[at++];
    polygons_.resize(size_t(nfaces));
    std::vector<uint32_t> distinct;
    for (vtkIdType f = 0; f < nfaces; ++f) {
        if (at >= end || s[at] < 0 || s[at] > end - at - 1) refuse(cell, "whose face stream is not one");
        std::vector<uint32_t>& face = polygons_[size_t(f)];
        face.clear();
        for (vtkIdType k = 1; k <= s[at]; ++k) {
            uint32_t id = point_id(cell, s[at + k]);
            distinct.push_back(id);
            if (face.empty() || face.back() != id) face.push_back(id);  // a vertex written twice in a row is one
        }
        while (face.size() > 1 && face.back() == face.front()) face.pop_back();
        at += s[at] + 1;
    }
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());

    Terms terms;
    glm::dvec3 centre(0.0);
    for (uint32_t id : distinct) {
        terms.emplace_back(id, 1.0 / double(distinct.size()));
        centre += position(id);
    }
    centre /= double(distinct.size());
    const uint32_t c = add(terms);
    // Which way the faces turn, from the volume they enclose about the centre: VTK writes them
    // with their normals out, but a file may have them all inward. Each child is then written
    // with a positive volume wherever the polyhedron is star-shaped about its centre; where it is
    // not, the children fold, and the renderer's orientation pass (build_topology) sees them.
    double six_volume = 0.0;
    for (const std::vector<uint32_t>& face : polygons_) {
        for (size_t k = 1; k + 1 < face.size(); ++k)
            six_volume += glm::dot(position(face[0]) - centre, glm::cross(position(face[k]) - centre, position(face[k + 1]) - centre));
    }
    const bool outward = six_volume >= 0.0;
    for (std::vector<uint32_t>& face : polygons_) {
        if (face.size() < 3) continue;  // no area: a face of one or two distinct vertices
        if (outward) std::reverse(face.begin() + 1, face.end());  // seen from the centre, as a child's base is
        const size_t n = face.size();
        if (n == 3) {
            const uint32_t tet[4] = {face[0], face[1], face[2], c};
            child(SM_TET, tet);
        } else if (n == 4) {
            // A quad that is not planar stays the pyramid's base as it is; the renderer splits
            // it along the same diagonal in both cells that have it.
            const uint32_t pyramid[5] = {face[0], face[1], face[2], face[3], c};
            child(SM_PYR, pyramid);
        } else {
            // A fan around the polygon's centre: exact for a convex planar polygon; a non-convex
            // one whose centre does not see every edge folds there, and a non-planar one becomes
            // the fan's triangles.
            terms.clear();
            for (uint32_t id : face) terms.emplace_back(id, 1.0 / double(n));
            const uint32_t fc = shared(polygon_centre, terms);
            for (size_t k = 0; k < n; ++k) {
                const uint32_t tet[4] = {fc, face[k], face[(k + 1) % n], c};
                child(SM_TET, tet);
            }
        }
    }
    end_cell(cell);
}

void Builder::serendipity(vtkIdType cell, const Completion& completion) {
    vtkIdType n;
    const vtkIdType* ids;
    grid_->GetCellPoints(cell, n, ids);
    if (n != vtkIdType(completion.nodes)) refuse(cell, "with " + std::to_string(n) + " points");
    uint32_t node[32];
    for (vtkIdType k = 0; k < n; ++k) node[k] = point_id(cell, ids[k]);
    Terms terms;
    for (size_t k = 0; k < completion.made.size(); ++k) {
        const Completion::Made& m = completion.made[k];
        terms.clear();
        for (const auto& [own, w] : m.terms) terms.emplace_back(node[own], w);
        node[completion.nodes + k] = m.on_face ? shared(serendipity_face, terms) : add(terms);
    }
    const QuadraticCut& cut = *completion.cut;
    for (size_t j = 0; j < cut.children.size(); ++j) {
        uint32_t v[8];
        for (uint k = 0; k < SM_VERTEX_COUNT[cut.types[j]]; ++k) v[k] = node[cut.children[j][k]];
        child(cut.types[j], v);
    }
    end_cell(cell);
}

}  // namespace

bool makes_derived_points(int vtk_type) { return vtk_type == VTK_POLYHEDRON || serendipity_completion(vtk_type); }

DerivedPoints derive_points(vtkUnstructuredGrid* grid, const std::string& name) {
    // One pass over the types, a byte a cell, and nothing more for a piece that needs none.
    const vtkIdType ncells = grid->GetNumberOfCells();
    vtkUnsignedCharArray* types = ncells > 0 ? grid->GetCellTypesArray() : nullptr;
    static const std::array<bool, 256> wanted = [] {
        std::array<bool, 256> w{};
        for (int t = 0; t < 256; ++t) w[size_t(t)] = makes_derived_points(t);
        return w;
    }();
    const unsigned char* type = types ? types->GetPointer(0) : nullptr;
    if (!type || std::none_of(type, type + ncells, [&](unsigned char t) { return wanted[t]; }) ||
        grid->GetNumberOfPoints() > vtkIdType(std::numeric_limits<uint32_t>::max())) {
        DerivedPoints none;
        none.first = uint32_t(std::min<vtkIdType>(grid->GetNumberOfPoints(), std::numeric_limits<uint32_t>::max()));
        return none;  // (too many points: convert_piece says so)
    }
    Builder b(grid, name);
    for (vtkIdType i = 0; i < ncells; ++i) {
        if (!wanted[type[i]]) continue;
        if (type[i] == VTK_POLYHEDRON) b.polyhedron(i);
        else b.serendipity(i, *serendipity_completion(type[i]));
    }
    return std::move(b.d);
}

void append_derived_values(const DerivedPoints& d, std::vector<double>& values) {
    if (d.size() == 0) return;
    if (values.size() != d.first) throw std::logic_error("append_derived_values: one value per piece point expected");
    values.resize(values.size() + d.size());
    for (size_t k = 0; k < d.size(); ++k) {
        double sum = 0.0;
        for (uint64_t j = d.start[k]; j < d.start[k + 1]; ++j) sum += d.term_weight[j] * values[d.term_point[j]];
        values[d.first + k] = sum;
    }
}

std::string cell_type_name(int type) {
    const char* name = vtkCellTypes::GetClassNameFromTypeId(type);
    return (name && *name) ? std::string(name) + " (VTK type " + std::to_string(type) + ")"
                           : "unknown VTK cell type " + std::to_string(type);
}

}  // namespace sm
