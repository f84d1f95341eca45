#include "renderer/vk/lists.h"

#include "shaders/compact.spv.h"
#include "shaders/composite.spv.h"
#include "shaders/scan.spv.h"

#include <cstring>

namespace sm {

ListPasses create_list_passes(const VulkanContext& ctx) {
    ListPasses p;
    p.scan = create_compute_pipeline(ctx, sm_scan_spv, sizeof sm_scan_spv, sizeof(ScanParams));
    p.compact = create_compute_pipeline(ctx, sm_compact_spv, sizeof sm_compact_spv, sizeof(CompactParams));
    p.composite = create_compute_pipeline(ctx, sm_composite_spv, sizeof sm_composite_spv, sizeof(CompositeParams));
    return p;
}

void destroy_list_passes(const VulkanContext& ctx, ListPasses& p) {
    destroy_pipeline(ctx, p.scan);
    destroy_pipeline(ctx, p.compact);
    destroy_pipeline(ctx, p.composite);
    for (Buffer& b : p.scan_totals) destroy_buffer(ctx, b);
    for (Buffer* b : {&p.counts, &p.offsets, &p.fragments, &p.image}) destroy_buffer(ctx, *b);
}

void record_prefix_sum(const VulkanContext& ctx, VkCommandBuffer cmd, ListPasses& passes, VkDeviceAddress from,
                       VkDeviceAddress to, uint64_t n, size_t level) {
    if (n > UINT32_MAX) throw std::invalid_argument("record_prefix_sum: more than 2^32 - 1 counts");
    const uint64_t per_block = uint64_t(SM_BLOCK_SIZE) * SM_SCAN_PER_INVOCATION;
    const uint64_t blocks = (n + per_block - 1) / per_block, invocations = (n + SM_SCAN_PER_INVOCATION - 1) / SM_SCAN_PER_INVOCATION;
    if (passes.scan_totals.size() <= level) passes.scan_totals.resize(level + 1);
    Buffer& totals = passes.scan_totals[level];
    reserve(ctx, totals, blocks * sizeof(uint), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    ScanParams s{from, to, totals.address, uint(n), SM_SCAN_BLOCKS};
    dispatch_blocks(ctx, cmd, passes.scan, invocations, &s, sizeof s);
    if (blocks == 1) return;  // one block: its scan is the whole answer
    compute_barrier(cmd);
    // The block totals, scanned in place, are what each block adds.
    record_prefix_sum(ctx, cmd, passes, s.totals, s.totals, blocks, level + 1);
    compute_barrier(cmd);
    s.phase = SM_SCAN_ADD;
    dispatch_blocks(ctx, cmd, passes.scan, invocations, &s, sizeof s);
}

std::vector<uint> prefix_sum_on_device(const VulkanContext& ctx, ListPasses& passes, const std::vector<uint>& counts) {
    Buffer& buffer = passes.counts;
    reserve(ctx, buffer, counts.size() * sizeof(uint), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    std::memcpy(buffer.mapped, counts.data(), counts.size() * sizeof(uint));
    submit_and_wait(ctx, [&](VkCommandBuffer cmd) {
        record_prefix_sum(ctx, cmd, passes, buffer.address, buffer.address, counts.size());
    });
    std::vector<uint> offsets(counts.size());
    std::memcpy(offsets.data(), buffer.mapped, counts.size() * sizeof(uint));
    return offsets;
}

std::vector<glm::vec4> composite_on_device(const VulkanContext& ctx, ListPasses& passes, uint lists, uint64_t pixels,
                                           const std::vector<uint>& counts, const std::vector<Fragment>& fragments,
                                           float termination) {
    if (counts.size() != uint64_t(lists) * pixels) throw std::invalid_argument("composite_on_device: counts are not lists x pixels");
    if (pixels == 0) return {};
    constexpr VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    reserve(ctx, passes.counts, counts.size() * sizeof(uint), storage);
    reserve(ctx, passes.offsets, counts.size() * sizeof(uint), storage);
    reserve(ctx, passes.fragments, fragments.size() * sizeof(Fragment), storage);
    reserve(ctx, passes.image, pixels * sizeof(glm::vec4), storage);
    std::memcpy(passes.counts.mapped, counts.data(), counts.size() * sizeof(uint));
    if (!fragments.empty()) std::memcpy(passes.fragments.mapped, fragments.data(), fragments.size() * sizeof(Fragment));
    CompositeParams c{passes.counts.address, passes.offsets.address, passes.fragments.address, passes.image.address,
                      uint(pixels), lists, termination, 0};
    submit_and_wait(ctx, [&](VkCommandBuffer cmd) {
        // List-major storage: the scan over every list's counts is where each list's pixel starts.
        record_prefix_sum(ctx, cmd, passes, c.counts, c.offsets, counts.size());
        compute_barrier(cmd);
        dispatch_blocks(ctx, cmd, passes.composite, pixels, &c, sizeof c);
    });
    std::vector<glm::vec4> out(pixels);
    std::memcpy(out.data(), passes.image.mapped, pixels * sizeof(glm::vec4));
    return out;
}

}  // namespace sm
