#include "renderer/rank_renderer.h"

#include "renderer/reference/cpu_marcher.h"

#include <chrono>
#include <stdexcept>

namespace sm {

void create_rank_renderer(RankRenderer& r, const Scene& scene, const DeviceDescription* device, Traversal traversal, Sampler sampler) {
    if (!device) {
        r.reference_bvh = build_shell_bvh(scene);
        return;
    }
    r.ctx = create_context(validation_requested(), device->index);
    r.device = r.ctx->device_name;
    r.marcher = create_gpu_marcher(*r.ctx, scene, traversal, sampler);
}

const char* traversal_in_use(const RankRenderer& r) { return r.ctx ? traversal_name(r.marcher.traversal) : "compute"; }

uint64_t traversal_bytes(const RankRenderer& r) { return r.ctx ? r.marcher.traversal_bytes : r.reference_bvh.bytes(); }

void destroy_rank_renderer(RankRenderer& r) {
    if (!r.ctx) return;
    destroy_gpu_marcher(r.marcher);
    uint32_t errors = *r.ctx->validation_errors;
    destroy_context(*r.ctx);
    r.ctx.reset();
    if (errors) throw VulkanError(std::to_string(errors) + " Vulkan validation errors (printed above)");
}

FragmentLists render_rank(RankRenderer& r, const Scene& scene, const FrameSettings& s, FrameTimes& times) {
    times = FrameTimes{};
    if (!r.ctx) {
        auto t0 = std::chrono::steady_clock::now();
        FragmentLists lists = render_cpu(scene, s, r.reference_bvh);
        times.integrate_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return lists;
    }
    return render_gpu(r.marcher, scene, s, &times);
}

GpuImage render_rank_image(RankRenderer& r, const Scene& scene, const FrameSettings& s, FrameTimes& times) {
    if (!r.ctx) throw std::logic_error("render_rank_image: the CPU reference composites its lists");
    times = FrameTimes{};
    return render_gpu_image(r.marcher, scene, s, &times);
}

void stage_values(RankRenderer& r, std::vector<std::vector<float>> values) { r.staged = std::move(values); }

void swap_values(RankRenderer& r, Scene& scene) {
    if (r.staged.size() != scene.scalars.size()) throw std::logic_error("swap_values: nothing staged for every cluster");
    if (r.ctx) set_values(r.marcher, r.staged);
    scene.scalars.swap(r.staged);
    r.staged.clear();
}

}  // namespace sm
