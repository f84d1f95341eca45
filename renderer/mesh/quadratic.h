// Quadratic cells as the linear cells the marcher renders: each is cut along its nodes into
// linear cells, so that curved edges are followed piecewise. The cells that have every node a
// cut needs (tet10, hex27, wedge18) are cut along their own nodes, so two cells that share a face
// cut it alike and a field's values need no new points. The serendipity cells (hex20, hex24,
// wedge15, pyramid13) lack face-centre and body-centre nodes: they are completed first with
// nodes made where their own shape functions put them (Completion; renderer/mesh/derived_points.h
// makes those points and their values), then cut as the complete cell. Inside a cell, quadratic
// interpolation becomes piecewise linear (trilinear for hexahedra).
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace sm {

struct QuadraticCut {
    uint32_t nodes = 0;                // the quadratic cell's nodes
    std::vector<uint8_t> types;        // each child's type: SM_TET, SM_PYR, SM_WED or SM_HEX
    std::vector<std::array<uint8_t, 8>> children;  // each child's nodes, in its type's VTK order
};

// The cut of a VTK cell type (VTK_QUADRATIC_TETRA, VTK_TRIQUADRATIC_HEXAHEDRON,
// VTK_BIQUADRATIC_QUADRATIC_WEDGE), or null for any other type.
const QuadraticCut* quadratic_cut(int vtk_type);

// A serendipity cell completed to a cell that has a cut: the completed cell's first `nodes`
// nodes are the cell's own, in the same order; each of the others is made, a weighted sum of the
// cell's nodes (the cell's shape functions at that node's parametric place, so that the completed
// cell's node sits where the cell's own interpolation puts it, and carries the value it
// interpolates there).
struct Completion {
    uint32_t nodes = 0;             // the serendipity cell's
    const QuadraticCut* cut = nullptr;  // of the completed cell: hex27, wedge18, or a pyramid with its base centre
    struct Made {
        std::vector<std::pair<uint8_t, double>> terms;  // (node of the cell, weight); weights sum to 1
        bool on_face = false;  // a face centre: a neighbour across that face makes the same point
    };
    std::vector<Made> made;         // the completed cell's nodes from `nodes` on
};

// The completion of VTK_QUADRATIC_HEXAHEDRON (20 nodes, to hex27),
// VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON (24, to hex27), VTK_QUADRATIC_WEDGE (15, to wedge18) or
// VTK_QUADRATIC_PYRAMID (13, to 14 nodes with the base centre, cut into 6 pyramids and 4
// tetrahedra), or null for any other type.
const Completion* serendipity_completion(int vtk_type);

}  // namespace sm
