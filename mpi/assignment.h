// Which rank renders which cluster. Pure: the exchange layer sends the result.
#pragma once

#include <cstdint>
#include <vector>

namespace sm {

// Balances clusters over ranks by element count: largest first, each to the least loaded rank,
// ties to the lowest rank. Returns the rank of each cluster. ranks must be at least 1.
std::vector<int> assign_clusters(const std::vector<uint64_t>& cells_per_cluster, int ranks);

}  // namespace sm
