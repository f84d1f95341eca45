// Rebuilding elements from their XOR records, the way the marcher does, and comparing the result
// with the ids the mesh stored.
#pragma once

#include "renderer/mesh/topology.h"

#include <algorithm>
#include <sstream>
#include <string>

namespace sm {

inline bool rebuild(uint type, TetRecord t, PyrRecord p, WedRecord w, HexRecord h, const uint (&K)[4], uint n,
                    uint (&v)[8]) {
    switch (type) {
        case SM_TET: return sm_tet_vertices(t, K, n, v);
        case SM_PYR: return sm_pyr_vertices(p, K, n, v);
        case SM_WED: return sm_wed_vertices(w, K, n, v);
        default: sm_hex_vertices(h, v); return true;
    }
}

// Element `index` of `type` rebuilt from the records the topology stores.
inline bool rebuild(const ClusterTopology& topo, uint type, uint index, const uint (&K)[4], uint n, uint (&v)[8]) {
    return rebuild(type, type == SM_TET ? topo.tets[index] : TetRecord{},
                   type == SM_PYR ? topo.pyramids[index] : PyrRecord{}, type == SM_WED ? topo.wedges[index] : WedRecord{},
                   type == SM_HEX ? topo.hexes[index] : HexRecord{}, K, n, v);
}

inline std::string ids_text(const uint* v, uint n) {
    std::ostringstream s;
    for (uint k = 0; k < n; ++k) s << (k ? " " : "") << v[k];
    return s.str();
}

// "" when rebuilt equals original.
inline std::string compare_ids(uint type, const uint* original, const uint (&rebuilt)[8]) {
    uint n = SM_VERTEX_COUNT[type];
    if (std::equal(original, original + n, rebuilt)) return "";
    return "stored " + ids_text(original, n) + ", rebuilt " + ids_text(rebuilt, n);
}

// Rebuilds an element from records made of its own ids and entry face K.
inline std::string check_rebuild(uint type, const uint (&v)[8], const uint (&K)[4], uint n) {
    uint out[8] = {};
    bool ok = rebuild(type, type == SM_TET ? tet_record(v) : TetRecord{}, type == SM_PYR ? pyr_record(v) : PyrRecord{},
                      type == SM_WED ? wed_record(v) : WedRecord{}, type == SM_HEX ? hex_record(v) : HexRecord{}, K, n, out);
    if (!ok) return "the record rejected face " + ids_text(K, n);
    return compare_ids(type, v, out);
}

}  // namespace sm
