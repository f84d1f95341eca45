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
    // Orientation, taken from the face graph (docs/rendering-contract.md, "Orientation").
    std::array<uint64_t, SM_ELEMENT_TYPES> rewound{};  // per type: cells re-wound to agree with their neighbours
    uint64_t unorientable_cells = 0;  // cells on a face that no winding makes agree; it stays on the shell
    uint64_t inverted_cells = 0;      // negative volume after orientation: folded cells
    uint64_t degenerate_cells = 0;    // (near) zero volume
};

// Matches faces, orients every cell and builds the shell and XOR records. Cells wound against
// their neighbours are relabelled in the cluster by their mirror permutation, which VTK
// interpolates identically, so the cluster's cell ids change but its field does not.
ClusterTopology build_topology(Cluster& cluster);

// The XOR records of one element from its ids in VTK order (canonicalized, see cells.h).
TetRecord tet_record(const uint* v);
PyrRecord pyr_record(const uint* v);
WedRecord wed_record(const uint* v);
HexRecord hex_record(const uint* v);

// Bytes each structure takes on the device; scalars are one field at one timestep, which the
// device keeps in the fourth word of each point's SM_DEVICE_POINT_BYTES (vertices: the rest).
struct MemoryReport {
    uint64_t vertices = 0;
    uint64_t scalars = 0;
    uint64_t connectivity = 0;
    uint64_t shell = 0;
    uint64_t elements_compact = 0;
    uint64_t elements_uncompacted = 0;  // four bytes per vertex id of every element
    uint64_t traversal = 0;             // the BLAS, their index buffers and the TLAS, or the BVH (compute, CPU reference)
    MemoryReport& operator+=(const MemoryReport& o);
};

MemoryReport memory_report(const Cluster& cluster, const ClusterTopology& topology);

}  // namespace sm
