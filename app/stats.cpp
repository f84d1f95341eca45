#include "app/stats.h"

namespace sm {

nlohmann::json frame_stats(const FrameResult& r) {
    FrameTotals t = frame_totals(r.ranks);
    const RankStats& most = t.slowest;
    nlohmann::json j = {{"frame_ms", r.frame_ms},
                        {"level", r.level},
                        {"width", r.width},
                        {"height", r.height},
                        {"integrate_ms", most.times.integrate_ms},
                        {"compact_ms", most.times.compact_ms},
                        {"exchange_ms", most.exchange.exchange_ms},
                        {"composite_ms", most.exchange.composite_ms},
                        {"gather_ms", most.exchange.gather_ms},
                        {"compositing_share", r.frame_ms > 0.0 ? std::max(0.0, 1.0 - most.times.integrate_ms / r.frame_ms) : 0.0},
                        {"fragments", t.fragments},
                        {"lost_segments", t.lost_segments},
                        {"bytes_exchanged", t.bytes_sent}};
    // Two-pass frames run the shell traversal alone first: the cost of the segment search.
    if (r.list_mode == SM_LISTS_STORE) j["segment_search_ms"] = most.times.segment_search_ms;
    return j;
}

nlohmann::json rank_stats(const std::vector<RankStats>& ranks, MemoryReport& memory) {
    nlohmann::json per_rank = nlohmann::json::array();
    for (size_t r = 0; r < ranks.size(); ++r) {
        const RankStats& x = ranks[r];
        memory += x.memory;
        per_rank.push_back({{"rank", r},
                            {"clusters", x.clusters},
                            {"clusters_from_rank0", x.received_clusters},
                            {"cells", x.cells},
                            {"fragments", x.fragments},
                            {"integrate_ms", x.times.integrate_ms},
                            {"compact_ms", x.times.compact_ms},
                            {"exchange_ms", x.exchange.exchange_ms},
                            {"composite_ms", x.exchange.composite_ms},
                            {"gather_ms", x.exchange.gather_ms},
                            {"bytes_sent", x.exchange.bytes_sent},
                            {"device", x.device},
                            {"traversal", x.traversal},
                            {"host", x.host}});
    }
    return per_rank;
}

nlohmann::json memory_json(const MemoryReport& m) {
    return {{"vertices_bytes", m.vertices},
            {"scalars_bytes", m.scalars},
            {"connectivity_bytes", m.connectivity},
            {"shell_bytes", m.shell},
            {"elements_compact_bytes", m.elements_compact},
            {"elements_uncompacted_bytes", m.elements_uncompacted}};
}

}  // namespace sm
