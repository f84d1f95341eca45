// What the marcher consumes for one cluster (thesis 3.1): face neighbours, the outward shell and
// the XOR-compacted elements, plus what they cost in memory.
#pragma once

#include "renderer/mesh/dataset.h"

namespace sm {

static_assert(sizeof(TetRecord) == 4 && sizeof(PyrRecord) == 16 && sizeof(WedRecord) == 16 && sizeof(HexRecord) == 32,
              "XOR records must match thesis figure 3.2");
static_assert(sizeof(ShellTriangle) == 16, "a shell entry is three vertex ids and an encoded element");

struct ClusterTopology {
    // Per type, SM_FACE_COUNT[type] entries per element in face-table order: the encoded element
    // across that face, or SM_NO_ELEMENT on the shell.
    std::array<std::vector<uint>, SM_ELEMENT_TYPES> neighbors;
    std::vector<ShellTriangle> shell;  // outward; quad halves first, in pairs
    uint shell_quad_triangles = 0;     // how many of shell are quad halves
    std::vector<TetRecord> tets;
    std::vector<PyrRecord> pyramids;
    std::vector<WedRecord> wedges;
    std::vector<HexRecord> hexes;
    uint64_t nonmanifold_faces = 0;    // faces of three or more elements; they stay on the shell
};

ClusterTopology build_topology(const Cluster& cluster);

// The XOR records of one element from its ids in VTK order (canonicalized, see cells.h).
TetRecord tet_record(const uint* v);
PyrRecord pyr_record(const uint* v);
WedRecord wed_record(const uint* v);
HexRecord hex_record(const uint* v);

// Bytes each structure takes on the device; scalars are one field at one timestep.
struct MemoryReport {
    uint64_t vertices = 0;
    uint64_t scalars = 0;
    uint64_t connectivity = 0;
    uint64_t shell = 0;
    uint64_t elements_compact = 0;
    uint64_t elements_uncompacted = 0;  // four bytes per vertex id of every element
    MemoryReport& operator+=(const MemoryReport& o);
};

MemoryReport memory_report(const Cluster& cluster, const ClusterTopology& topology);

}  // namespace sm
