#include "renderer/mesh/quadratic.h"

#include "shaders/shared/elements.h"

#include <glm/vec3.hpp>
#include <vtkCellType.h>

#include <map>
#include <stdexcept>
#include <tuple>

namespace sm {
namespace {

using Key = std::tuple<int, int, int>;

// A cell's nodes by their place in its parameter space, counted in half edges: the corners at
// 0 and 2, an edge's middle node at the mean of its ends, a face's centre at the mean of its
// corners. `pairs` and `quads` list them in VTK's node order after the corners.
std::map<Key, uint8_t> node_places(const std::vector<glm::ivec3>& corners, const std::vector<std::array<int, 2>>& pairs,
                                   const std::vector<std::array<int, 4>>& quads, bool centre) {
    std::map<Key, uint8_t> at;
    auto add = [&](glm::ivec3 p) { at.emplace(Key{p.x, p.y, p.z}, uint8_t(at.size())); };
    for (glm::ivec3 c : corners) add(c);
    for (auto [a, b] : pairs) add((corners[a] + corners[b]) / 2);
    for (auto q : quads) add((corners[q[0]] + corners[q[1]] + corners[q[2]] + corners[q[3]]) / 4);
    if (centre) add(glm::ivec3(1));
    return at;
}

uint8_t node(const std::map<Key, uint8_t>& at, glm::ivec3 p) {
    auto it = at.find(Key{p.x, p.y, p.z});
    if (it == at.end()) throw std::logic_error("quadratic_cut: a child names a node its cell lacks");
    return it->second;
}

QuadraticCut tet10() {
    QuadraticCut c{SM_TET, 10, {}};
    // VTK's mid-edge nodes: 4 (0,1), 5 (1,2), 6 (2,0), 7 (0,3), 8 (1,3), 9 (2,3). A tetrahedron at
    // each corner, and the octahedron left between them cut around its diagonal 4-9.
    c.children = {{0, 4, 6, 7}, {4, 1, 5, 8}, {6, 5, 2, 9}, {7, 8, 9, 3},
                  {4, 9, 5, 8}, {4, 9, 8, 7}, {4, 9, 7, 6}, {4, 9, 6, 5}};
    return c;
}

// The face centres in the order of vtkTriQuadraticHexahedron's parametric coordinates (x = 0,
// x = 1, y = 0, y = 1, z = 0, z = 1), which its shape functions follow.
QuadraticCut hex27() {
    const std::vector<glm::ivec3> corners = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, 2}};
    auto at = node_places(corners, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}},
                          {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}}, true);
    QuadraticCut c{SM_HEX, 27, {}};
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x) {
                std::array<uint8_t, 8> child{};
                for (int k = 0; k < 8; ++k) child[k] = node(at, glm::ivec3(x, y, z) + corners[k] / 2);
                c.children.push_back(child);
            }
    return c;
}

QuadraticCut wedge18() {
    const std::vector<glm::ivec3> corners = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 2}, {2, 0, 2}, {0, 2, 2}};
    auto at = node_places(corners, {{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}, {0, 3}, {1, 4}, {2, 5}},
                          {{0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}}, false);
    // The triangle cut into its three corner triangles and the middle one, in two layers.
    const glm::ivec3 triangles[4][3] = {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                                        {{1, 0, 0}, {2, 0, 0}, {1, 1, 0}},
                                        {{0, 1, 0}, {1, 1, 0}, {0, 2, 0}},
                                        {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}}};
    QuadraticCut c{SM_WED, 18, {}};
    for (int z = 0; z < 2; ++z)
        for (const auto& t : triangles) {
            std::array<uint8_t, 8> child{};
            for (int k = 0; k < 3; ++k) {
                child[k] = node(at, t[k] + glm::ivec3(0, 0, z));
                child[k + 3] = node(at, t[k] + glm::ivec3(0, 0, z + 1));
            }
            c.children.push_back(child);
        }
    return c;
}

}  // namespace

const QuadraticCut* quadratic_cut(int vtk_type) {
    static const QuadraticCut tet = tet10(), hex = hex27(), wedge = wedge18();
    switch (vtk_type) {
        case VTK_QUADRATIC_TETRA: return &tet;
        case VTK_TRIQUADRATIC_HEXAHEDRON: return &hex;
        case VTK_BIQUADRATIC_QUADRATIC_WEDGE: return &wedge;
        default: return nullptr;
    }
}

}  // namespace sm
