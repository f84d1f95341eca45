// Hand-built clusters with shells that can be counted on paper.
#pragma once

#include "renderer/mesh/dataset.h"

#include <utility>
#include <vector>

namespace sm {

struct CellSpec {
    uint type;
    std::vector<uint> ids;  // VTK order
};

// A cluster of the given cells, canonicalized as the loader leaves it.
Cluster make_cluster(std::vector<glm::vec3> points, const std::vector<CellSpec>& cells);

// nx * ny * nz unit cubes as hexahedra.
Cluster hex_grid(uint nx, uint ny, uint nz);

// The same grid with every cube split into six tetrahedra (the Kuhn split: conforming).
Cluster tet_grid(uint nx, uint ny, uint nz);

}  // namespace sm
