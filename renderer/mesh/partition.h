// Splitting a piece into clusters, as a solver's domain decomposition would.
#pragma once

#include "renderer/mesh/dataset.h"

namespace sm {

// A cluster id for each cell (cells by type, then in order), from METIS's dual-graph partition
// with faces as the adjacency (three shared points), so that parts are face-connected and
// non-convex, like a solver's.
std::vector<uint> metis_labels(const Cluster& whole, uint parts);

// The non-empty clusters that labels (one per cell, each below parts) make of whole. Each keeps
// only the points its cells use, numbered in Z-order of their positions (ties by their ids in
// whole), so that clusters sharing a quad split it alike; points on an interface belong to every
// cluster that uses them.
std::vector<Cluster> split_cluster(const Cluster& whole, const std::vector<uint>& labels, uint parts);

}  // namespace sm
