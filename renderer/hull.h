// Which shell triangles lie on the convex hull of a rank's shells: a ray that leaves through one
// has every shell triangle of the rank behind the plane it just crossed, so it meets none again,
// and the marcher skips the search for a next segment that would find nothing
// (shaders/shared/segment_search.h, sm_next_segment). Exact up to float rounding: a vertex within
// 1e-7 of the scene's size (its diagonal plus its largest coordinate) of the plane counts as on it.
#pragma once

#include "renderer/mesh/topology.h"

#include <vector>

namespace sm {

// Per cluster, bit i % 32 of word i / 32 set where shell triangle i is on the hull of every
// cluster's shell. Each triangle's test visits at most 1,024 nodes (HULL_VISITS) of a tree over
// the shell vertices; one that needs more is left off the hull, which only costs its rays the search.
std::vector<std::vector<uint>> hull_triangles(const std::vector<Cluster>& clusters, const std::vector<ClusterTopology>& topology);

}  // namespace sm
