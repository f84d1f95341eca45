// The statistics `render --stats`, `view --stats` and `info --json` write: one layout of a frame's
// entry and of the memory report, whichever command writes them.
#pragma once

#include "app/session.h"

#include <nlohmann/json.hpp>

namespace sm {

// One frame: its size and level, each phase as the slowest rank took it, rank 0's wall time
// (frame_ms), and the counts summed over the ranks; segment_search_ms for two-pass frames.
nlohmann::json frame_stats(const FrameResult& r);

// Each rank's part of the frame; memory gets every rank's report added to it.
nlohmann::json rank_stats(const std::vector<RankStats>& ranks, MemoryReport& memory);

nlohmann::json memory_json(const MemoryReport& m);

}  // namespace sm
