// Element geometry the preprocessor needs: orientation, volume, the canonical vertex order that
// the XOR records assume.
#pragma once

#include "renderer/mesh/dataset.h"

namespace sm {

// Signed volume (world units cubed) from the outward faces, quads split as sm_quad_split does.
double signed_volume(uint type, const uint* ids, const std::vector<glm::vec3>& points);

// Longest edge of the element's bounding box, world units.
double element_size(uint type, const uint* ids, const std::vector<glm::vec3>& points);

// Relabels an element as its mirror image (the same cell with its faces turned inside out),
// which turns an inverted element into a positive one. Interpolation does not change.
void mirror(uint type, uint* ids);

// Puts an element in the order its XOR record assumes: a tet as sm_tet_canonical orders it, a
// pyramid's base turned half way when v0 > v2, a wedge that repeats an id turned until its record
// rebuilds it from every face. Only relabels by rotations: the cell and its interpolation stay
// the same.
void canonicalize(uint type, uint* ids);

// Canonicalizes every element. Vertex ids decide the order, so this comes after any renumbering.
void canonicalize_cells(Cluster& cluster);

}  // namespace sm
