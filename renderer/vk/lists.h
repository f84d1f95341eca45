// The deep compositor's list passes on the device (thesis 4.1): prefix sums over per-pixel
// counts, compaction of fixed-capacity lists into one contiguous buffer, and compositing each
// pixel's fragments in depth order. Their CPU twins: prefix_offsets, pack and composite_region.
#pragma once

#include "renderer/frame.h"
#include "renderer/vk/compute.h"

namespace sm {

struct ListPasses {
    ComputePipeline scan, compact, composite;
    // Made at the first frame and grown when a frame needs more, never per frame.
    std::vector<Buffer> scan_totals;  // per level of the recursive scan: its block totals
    Buffer counts, offsets, fragments, image;  // composite_on_device's inputs and output; image also render_gpu_image's
};

ListPasses create_list_passes(const VulkanContext& ctx);
void destroy_list_passes(const VulkanContext& ctx, ListPasses& p);

// Records the exclusive prefix sum of n uints at `from` into `to` (may be the same address),
// with the block totals in passes.scan_totals, which must stay untouched until the commands have run.
void record_prefix_sum(const VulkanContext& ctx, VkCommandBuffer cmd, ListPasses& passes, VkDeviceAddress from,
                       VkDeviceAddress to, uint64_t n, size_t level = 0);

// The prefix sum alone: uploads, scans, reads back.
std::vector<uint> prefix_sum_on_device(const VulkanContext& ctx, ListPasses& passes, const std::vector<uint>& counts);

// Composites `lists` lists of per-pixel fragments as composite_region does: counts[l * pixels + p]
// fragments of list l for pixel p, stored list by list and in each list pixel by pixel, up to the
// opacity termination.
std::vector<glm::vec4> composite_on_device(const VulkanContext& ctx, ListPasses& passes, uint lists, uint64_t pixels,
                                           const std::vector<uint>& counts, const std::vector<Fragment>& fragments,
                                           float termination);

}  // namespace sm
