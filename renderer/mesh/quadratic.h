// Quadratic cells as the linear cells the marcher renders: each is cut along its own nodes into
// eight cells of one linear type, so that curved edges are followed piecewise. No node is made,
// so two cells that share a face cut it alike, and a field's values need no new points. Inside a
// cell, quadratic interpolation becomes piecewise linear (trilinear for hexahedra).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace sm {

struct QuadraticCut {
    uint32_t type = 0;   // SM_TET, SM_WED or SM_HEX: the type of every child
    uint32_t nodes = 0;  // the quadratic cell's nodes
    std::vector<std::array<uint8_t, 8>> children;  // each child's nodes, in its type's VTK order
};

// The cut of a VTK cell type (VTK_QUADRATIC_TETRA, VTK_TRIQUADRATIC_HEXAHEDRON,
// VTK_BIQUADRATIC_QUADRATIC_WEDGE), or null for any other type.
const QuadraticCut* quadratic_cut(int vtk_type);

}  // namespace sm
