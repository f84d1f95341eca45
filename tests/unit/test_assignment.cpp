#include "mpi/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace sm;

TEST(Assignment, LargestFirstToLeastLoaded) {
    std::vector<int> r = assign_clusters({10, 40, 30, 20}, 2);
    // 40 -> 0, 30 -> 1, 20 -> 1 (30 < 40), 10 -> 0 (40 vs 50): loads 50 and 50.
    EXPECT_EQ(r, (std::vector<int>{0, 0, 1, 1}));
}

TEST(Assignment, MoreRanksThanClustersLeavesRanksIdle) {
    std::vector<int> r = assign_clusters({5, 7}, 4);
    EXPECT_EQ(r, (std::vector<int>{1, 0}));
}

TEST(Assignment, EqualSizesSpreadEvenly) {
    std::vector<int> r = assign_clusters(std::vector<uint64_t>(9, 100), 3);
    for (int rank = 0; rank < 3; ++rank) EXPECT_EQ(std::count(r.begin(), r.end(), rank), 3) << "rank " << rank;
}

TEST(Assignment, NoRanksIsAnError) { EXPECT_THROW(assign_clusters({1}, 0), std::invalid_argument); }
