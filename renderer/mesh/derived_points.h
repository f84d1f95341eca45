// Derived points: the points a piece's polyhedra and serendipity cells need but the piece lacks
// (a polyhedron's centre and its polygons' centres; a hex20's face and body centres), each a
// weighted sum of the piece's own points, and the linear cells those cells become over them.
//
// They are made from the piece's cells alone (and, for which way a polyhedron's faces turn, its
// points, which no timestep may move), so every timestep of a series makes the same list. A
// cluster's point that is derived point k has the index `first + k` in its piece (Cluster::
// piece_points), and each timestep's values of the piece, once append_derived_values has added
// theirs, serve it as they serve the piece's own points.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

namespace sm {

struct DerivedPoints {
    uint32_t first = 0;  // the piece's own point count: derived point k is piece point first + k
    // Derived point k is the sum of weight * piece point over the terms [start[k], start[k + 1]).
    std::vector<uint64_t> start{0};
    std::vector<uint32_t> term_point;  // a piece point's id (never a derived point's)
    std::vector<double> term_weight;

    // The cells that need them, as linear cells, in file order: VTK cell cells[i] is the children
    // [child_start[i], child_start[i + 1]), each of type child_type and SM_VERTEX_COUNT of its
    // type's ids in child_ids, one child after the other, in VTK order (ids from `first` on are
    // derived points).
    std::vector<int64_t> cells;  // increasing
    std::vector<uint64_t> child_start{0};
    std::vector<uint8_t> child_type;
    std::vector<uint32_t> child_ids;

    size_t size() const { return start.size() - 1; }
};

// Whether cells of this VTK type make derived points: VTK_POLYHEDRON, and the serendipity
// cells of serendipity_completion (renderer/mesh/quadratic.h).
bool makes_derived_points(int vtk_type);

// The derived points and cells of a piece; none, after one look at each cell's type, where no
// cell makes any. A polyhedron is cut around its centre (the mean of its distinct points): a
// triangle face into a tetrahedron with the centre, a quad into a pyramid with the centre as
// its apex, a polygon of five or more vertices into a fan of tetrahedra around the polygon's
// centre (the mean of its vertices). A serendipity cell is completed (Completion) and cut as the
// complete cell. A face centre is one point for every cell that has the face (polygons and
// serendipity faces by their sorted vertex ids), so neighbours cut a shared face alike. Throws
// InputError, naming `name` and the cell, on a cell with the wrong node count, a point id out of
// range or a face stream that is not one.
DerivedPoints derive_points(vtkUnstructuredGrid* grid, const std::string& name);

// Appends each derived point's value to values (one per piece point): the weighted sum of the
// values of its terms.
void append_derived_values(const DerivedPoints& derived, std::vector<double>& values);

// A VTK cell type named for messages: "vtkQuadraticHexahedron (VTK type 25)".
std::string cell_type_name(int vtk_type);

}  // namespace sm
