// The memory report as the JSON that `info --json` and `render --stats` share.
#pragma once

#include "renderer/mesh/topology.h"

#include <nlohmann/json.hpp>

namespace sm {

inline nlohmann::json memory_json(const MemoryReport& m) {
    return {{"vertices_bytes", m.vertices},
            {"scalars_bytes", m.scalars},
            {"connectivity_bytes", m.connectivity},
            {"shell_bytes", m.shell},
            {"elements_compact_bytes", m.elements_compact},
            {"elements_uncompacted_bytes", m.elements_uncompacted}};
}

}  // namespace sm
