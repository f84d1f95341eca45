#include "tests/unit/mesh_builder.h"

#include "renderer/mesh/cells.h"

namespace sm {

Cluster make_cluster(std::vector<glm::vec3> points, const std::vector<CellSpec>& cells) {
    Cluster c;
    c.name = "hand-built";
    c.points = std::move(points);
    for (const CellSpec& s : cells) c.cells[s.type].insert(c.cells[s.type].end(), s.ids.begin(), s.ids.end());
    canonicalize_cells(c);
    return c;
}

namespace {

std::vector<glm::vec3> grid_points(uint nx, uint ny, uint nz) {
    std::vector<glm::vec3> p;
    for (uint k = 0; k <= nz; ++k)
        for (uint j = 0; j <= ny; ++j)
            for (uint i = 0; i <= nx; ++i) p.emplace_back(float(i), float(j), float(k));
    return p;
}

// The eight corners of cube (i, j, k) in VTK hexahedron order.
std::vector<uint> cube(uint nx, uint ny, uint i, uint j, uint k) {
    auto id = [&](uint a, uint b, uint c) { return a + (nx + 1) * (b + (ny + 1) * c); };
    return {id(i, j, k),         id(i + 1, j, k),         id(i + 1, j + 1, k),         id(i, j + 1, k),
            id(i, j, k + 1),     id(i + 1, j, k + 1),     id(i + 1, j + 1, k + 1),     id(i, j + 1, k + 1)};
}

}  // namespace

Cluster hex_grid(uint nx, uint ny, uint nz) {
    std::vector<CellSpec> cells;
    for (uint k = 0; k < nz; ++k)
        for (uint j = 0; j < ny; ++j)
            for (uint i = 0; i < nx; ++i) cells.push_back({SM_HEX, cube(nx, ny, i, j, k)});
    return make_cluster(grid_points(nx, ny, nz), cells);
}

Cluster tet_grid(uint nx, uint ny, uint nz) {
    // Six tets around the diagonal v0-v6, each a path v0 -> v_a -> v_b -> v6 along cube edges.
    const uint paths[6][2] = {{1, 2}, {3, 2}, {1, 5}, {4, 5}, {3, 7}, {4, 7}};
    std::vector<CellSpec> cells;
    std::vector<glm::vec3> p = grid_points(nx, ny, nz);
    for (uint k = 0; k < nz; ++k)
        for (uint j = 0; j < ny; ++j)
            for (uint i = 0; i < nx; ++i) {
                std::vector<uint> h = cube(nx, ny, i, j, k);
                for (const auto& path : paths) {
                    std::vector<uint> t = {h[0], h[path[0]], h[path[1]], h[6]};
                    if (signed_volume(SM_TET, t.data(), p) < 0) mirror(SM_TET, t.data());
                    cells.push_back({SM_TET, t});
                }
            }
    return make_cluster(p, cells);
}

}  // namespace sm
