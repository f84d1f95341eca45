// The marcher on a Vulkan device: the scene's buffers, BLAS per cluster and TLAS, and frames.
#pragma once

#include "renderer/frame.h"
#include "renderer/traversal.h"
#include "renderer/vk/lists.h"

namespace sm {

struct ClusterBuffers {
    Buffer tets, pyramids, wedges, hexes, shell, hull, indices;
    Buffer neighbors[4];
    Buffer points;  // per point x, y, z and the shown timestep's value (SM_DEVICE_POINT_BYTES)
    AccelStructure blas;  // ray-query traversal only
};

// What a frame writes, made at the first frame and grown only when a frame needs more (a larger
// size, more fragments): never allocated per frame.
struct FrameBuffers {
    Buffer frame;                         // FrameParams
    Buffer tf;                            // TransferTable::entries, made with the marcher: it has a view
    VkBufferView tf_texels = VK_NULL_HANDLE;  // tf as RGBA32F texels, as the marcher reads it (SM_BINDING_TF)
    Buffer counts, offsets, fragments;    // per pixel; fragments as the list mode stores them
    Buffer packed_offsets, packed;        // compacted: the lists as the compositor reads them
};

struct GpuMarcher {
    const VulkanContext* ctx = nullptr;  // not owned
    Traversal traversal = Traversal::RayQuery;  // never Auto once made
    uint64_t traversal_bytes = 0;        // the BLAS, their index buffers and the TLAS, or the BVH's nodes and triangles
    uint64_t resident_bytes = 0;         // every buffer made with the marcher, the traversal's among them
    std::vector<ClusterBuffers> clusters;
    Buffer cluster_table;                // ClusterRecord[], host-visible
    Buffer march_stats;                  // uint[SM_STAT_COUNT], host-visible
    AccelStructure tlas;                 // ray-query traversal
    Buffer bvh_nodes, bvh_triangles;     // compute traversal; bvh_nodes the element BVH for point queries
    Buffer bvh_elements, element_ids;    // point-query sampler
    uint bvh_node_count = 0;
    MarchPipeline pipeline;
    MarchPipeline lit_pipeline;          // lit frames' variant (SM_LIGHTING), made on the first
    Sampler sampler = Sampler::March;
    ListPasses lists;
    FrameBuffers targets;
};

// Throws VulkanError when traversal is RayQuery and the device has no ray queries. The
// point-query sampler uses no shell traversal (traversal is then Compute: no ray queries).
GpuMarcher create_gpu_marcher(const VulkanContext& ctx, const Scene& scene, Traversal traversal = Traversal::Auto,
                              Sampler sampler = Sampler::March);
void destroy_gpu_marcher(GpuMarcher& m);

// Writes one value per point of each cluster into its points' w, where the marcher reads them:
// between frames only. A strided write of 4 bytes per point (a read-ahead keeps the next
// timestep's values on the host until then, rather than a second copy of the points here).
void set_values(GpuMarcher& m, const std::vector<std::vector<float>>& values);

// The frame's fragment lists, compacted on the device: pixel by pixel in one buffer, offsets the
// prefix sum of the counts, as the deep compositor sends them.

FragmentLists render_gpu(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, FrameTimes* times = nullptr);

// A frame for a job of one rank, whose lists hold the whole image: fixed lists composited by the
// marcher as it leaves them, two-pass lists where it left them, as composite_on_device composites
// what it is sent; no compaction and no copy of the lists (about 8 ms of a 512x512 flange frame
// on lavapipe, and the compositing pass 3% more).
struct GpuImage {
    std::vector<glm::vec4> rgba;  // premultiplied, per pixel
    std::vector<uint> counts;     // fragments per pixel
    uint lost_segments = 0;       // as FragmentLists::lost_segments
};
GpuImage render_gpu_image(GpuMarcher& m, const Scene& scene, const FrameSettings& settings, FrameTimes* times = nullptr);

}  // namespace sm
