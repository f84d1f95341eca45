// What renders one rank's clusters, made once per session: the GPU marcher on its Vulkan device,
// or the CPU reference. Built before the first frame, so that frame timings leave out BVH builds
// and pipeline compilation.
#pragma once

#include "renderer/bvh.h"
#include "renderer/vk/gpu_marcher.h"

#include <optional>

namespace sm {

struct RankRenderer {
    std::optional<VulkanContext> ctx;  // none: the CPU reference renders
    GpuMarcher marcher;
    ShellBvh reference_bvh;            // the CPU reference's shell queries
    std::string device = "CPU reference";
    // Per cluster, per point: values staged for the next swap_values, on the host (the CPU
    // reference reads the scene's; swap_values writes them into the GPU's points).
    std::vector<std::vector<float>> staged;
};

// On `device` (pick_device's), or the CPU reference where device is null.
void create_rank_renderer(RankRenderer& r, const Scene& scene, const DeviceDescription* device, Traversal traversal, Sampler sampler);
// Throws VulkanError when validation reported errors during the session.
void destroy_rank_renderer(RankRenderer& r);

// How r finds shell entries and exits (as --traversal names it; the reference searches the BVH),
// and the bytes of what it searches.
const char* traversal_in_use(const RankRenderer& r);
uint64_t traversal_bytes(const RankRenderer& r);

FragmentLists render_rank(RankRenderer& r, const Scene& scene, const FrameSettings& s, FrameTimes& times);
// The frame composited on r's device (render_gpu_image), for a job of one rank; r has a device.
GpuImage render_rank_image(RankRenderer& r, const Scene& scene, const FrameSettings& s, FrameTimes& times);

// Values for every cluster of the scene, for the frames after swap_values. May run on another
// thread while a frame renders; not beside another stage_values or swap_values.
void stage_values(RankRenderer& r, std::vector<std::vector<float>> values);
// Between frames: the staged values become the scene's.
void swap_values(RankRenderer& r, Scene& scene);

}  // namespace sm
