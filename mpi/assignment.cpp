#include "mpi/assignment.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace sm {

std::vector<int> assign_clusters(const std::vector<uint64_t>& cells_per_cluster, int ranks) {
    if (ranks < 1) throw std::invalid_argument("assign_clusters: at least one rank is needed");
    std::vector<size_t> order(cells_per_cluster.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return cells_per_cluster[a] > cells_per_cluster[b]; });
    std::vector<uint64_t> load(size_t(ranks), 0);
    std::vector<int> rank_of(cells_per_cluster.size(), 0);
    for (size_t c : order) {
        int r = int(std::min_element(load.begin(), load.end()) - load.begin());
        rank_of[c] = r;
        load[size_t(r)] += cells_per_cluster[c];
    }
    return rank_of;
}

}  // namespace sm
