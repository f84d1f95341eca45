#include "renderer/mesh/quadratic.h"

#include "shaders/shared/elements.h"

#include <glm/ext/vector_double3.hpp>
#include <glm/vec3.hpp>
#include <vtkBiQuadraticQuadraticHexahedron.h>
#include <vtkBiQuadraticQuadraticWedge.h>
#include <vtkCellType.h>
#include <vtkNew.h>
#include <vtkQuadraticHexahedron.h>
#include <vtkQuadraticPyramid.h>
#include <vtkQuadraticWedge.h>
#include <vtkTriQuadraticHexahedron.h>

#include <cmath>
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
    QuadraticCut c{10, {}, {}};
    // VTK's mid-edge nodes: 4 (0,1), 5 (1,2), 6 (2,0), 7 (0,3), 8 (1,3), 9 (2,3). A tetrahedron at
    // each corner, and the octahedron left between them cut around its diagonal 4-9.
    c.children = {{0, 4, 6, 7}, {4, 1, 5, 8}, {6, 5, 2, 9}, {7, 8, 9, 3},
                  {4, 9, 5, 8}, {4, 9, 8, 7}, {4, 9, 7, 6}, {4, 9, 6, 5}};
    c.types.assign(c.children.size(), SM_TET);
    return c;
}

// The face centres in the order of vtkTriQuadraticHexahedron's parametric coordinates (x = 0,
// x = 1, y = 0, y = 1, z = 0, z = 1), which its shape functions follow.
QuadraticCut hex27() {
    const std::vector<glm::ivec3> corners = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, 2}};
    auto at = node_places(corners, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}},
                          {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}}, true);
    QuadraticCut c{27, {}, {}};
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 2; ++x) {
                std::array<uint8_t, 8> child{};
                for (int k = 0; k < 8; ++k) child[k] = node(at, glm::ivec3(x, y, z) + corners[k] / 2);
                c.children.push_back(child);
                c.types.push_back(SM_HEX);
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
    QuadraticCut c{18, {}, {}};
    for (int z = 0; z < 2; ++z)
        for (const auto& t : triangles) {
            std::array<uint8_t, 8> child{};
            for (int k = 0; k < 3; ++k) {
                child[k] = node(at, t[k] + glm::ivec3(0, 0, z));
                child[k + 3] = node(at, t[k] + glm::ivec3(0, 0, z + 1));
            }
            c.children.push_back(child);
            c.types.push_back(SM_WED);
        }
    return c;
}

// A quadratic pyramid with its base centre (node 13), cut along its nodes as halving every edge
// cuts a pyramid: a pyramid on each base corner, one under the apex, one upside down between
// them with its apex on the base centre, and four tetrahedra on the base's mid-edge nodes.
// Places in quarter edges, so that the mid-edge nodes towards the apex fall on the grid.
QuadraticCut pyramid14() {
    const std::vector<glm::ivec3> corners = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {2, 2, 4}};
    auto at = node_places(corners, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 4}, {1, 4}, {2, 4}, {3, 4}}, {{0, 1, 2, 3}}, false);
    auto mid = [&](int a, int b) { return node(at, (corners[a] + corners[b]) / 2); };
    const uint8_t centre = node(at, {2, 2, 0}), apex = 4;
    QuadraticCut c{14, {}, {}};
    for (int i = 0; i < 4; ++i) {
        int next = (i + 1) % 4, last = (i + 3) % 4;
        c.children.push_back({uint8_t(i), mid(i, next), centre, mid(last, i), mid(i, 4)});
        c.types.push_back(SM_PYR);
    }
    c.children.push_back({mid(0, 4), mid(1, 4), mid(2, 4), mid(3, 4), apex});
    c.children.push_back({mid(0, 4), mid(3, 4), mid(2, 4), mid(1, 4), centre});
    c.types.insert(c.types.end(), 2, SM_PYR);
    for (int i = 0; i < 4; ++i) {
        int next = (i + 1) % 4;
        c.children.push_back({mid(i, next), mid(i, 4), mid(next, 4), centre});
        c.types.push_back(SM_TET);
    }
    return c;
}

glm::dvec3 place(const double* pcoords, uint32_t k) { return {pcoords[3 * k], pcoords[3 * k + 1], pcoords[3 * k + 2]}; }

// Whether a place in a cell's parameter space is on the cell's boundary: a coordinate at 0 or 1,
// or, in a wedge, on its r + s = 1 face.
bool on_boundary(glm::dvec3 p, bool wedge) {
    for (int k = 0; k < 3; ++k)
        if (p[k] == 0.0 || p[k] == 1.0) return true;
    return wedge && p.x + p.y == 1.0;
}

// Cell's completion to `cut`, whose nodes are at `places` in Cell's parameter space: the shape
// functions of Cell at each node it lacks.
template <class Cell>
Completion complete(const QuadraticCut* cut, const std::vector<glm::dvec3>& places, bool wedge) {
    vtkNew<Cell> cell;
    Completion c;
    c.nodes = uint32_t(cell->GetNumberOfPoints());
    c.cut = cut;
    if (places.size() != cut->nodes || c.nodes > cut->nodes) throw std::logic_error("serendipity_completion: node counts");
    const double* own = cell->GetParametricCoords();
    for (uint32_t k = 0; k < c.nodes; ++k)
        if (place(own, k) != places[k])
            throw std::logic_error("serendipity_completion: the cell's nodes are not the completed cell's first nodes");
    for (uint32_t k = c.nodes; k < cut->nodes; ++k) {
        double p[3] = {places[k].x, places[k].y, places[k].z}, w[32] = {};
        Cell::InterpolationFunctions(p, w);
        Completion::Made m;
        for (uint32_t j = 0; j < c.nodes; ++j)
            if (std::abs(w[j]) > 1e-12) m.terms.emplace_back(uint8_t(j), w[j]);
        m.on_face = on_boundary(places[k], wedge);
        c.made.push_back(m);
    }
    return c;
}

template <class Cell>
std::vector<glm::dvec3> places_of() {
    vtkNew<Cell> cell;
    std::vector<glm::dvec3> places;
    for (vtkIdType k = 0; k < cell->GetNumberOfPoints(); ++k) places.push_back(place(cell->GetParametricCoords(), uint32_t(k)));
    return places;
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

const Completion* serendipity_completion(int vtk_type) {
    static const QuadraticCut pyramid = pyramid14();
    static const std::vector<glm::dvec3> hex_places = places_of<vtkTriQuadraticHexahedron>(),
                                         wedge_places = places_of<vtkBiQuadraticQuadraticWedge>(),
                                         pyramid_places = [] {
                                             std::vector<glm::dvec3> p = places_of<vtkQuadraticPyramid>();
                                             p.push_back(0.25 * (p[0] + p[1] + p[2] + p[3]));  // the base centre
                                             return p;
                                         }();
    static const Completion hex20 = complete<vtkQuadraticHexahedron>(quadratic_cut(VTK_TRIQUADRATIC_HEXAHEDRON), hex_places, false),
                            hex24 = complete<vtkBiQuadraticQuadraticHexahedron>(quadratic_cut(VTK_TRIQUADRATIC_HEXAHEDRON), hex_places, false),
                            wedge15 = complete<vtkQuadraticWedge>(quadratic_cut(VTK_BIQUADRATIC_QUADRATIC_WEDGE), wedge_places, true),
                            pyramid13 = complete<vtkQuadraticPyramid>(&pyramid, pyramid_places, false);
    switch (vtk_type) {
        case VTK_QUADRATIC_HEXAHEDRON: return &hex20;
        case VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON: return &hex24;
        case VTK_QUADRATIC_WEDGE: return &wedge15;
        case VTK_QUADRATIC_PYRAMID: return &pyramid13;
        default: return nullptr;
    }
}

}  // namespace sm
