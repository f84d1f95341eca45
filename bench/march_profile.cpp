// Where a marcher frame's time goes (issue 10), on one mesh at one size with shellmarch's default
// view, dt, unit distance and transfer function: the frame; the same with dt ten times larger
// (samples); the shell queries alone (queries.comp, the ray-query floor); and the element steps
// and samples the frame takes (march.comp built with SM_COUNT_STEPS), for the cost per step, with
// how full the SIMD groups were while they took them. Each time is the median integrate time
// over RUNS frames, after one warm-up frame.
//
//   build/bench_march_profile FILE FIELD [SIZE] [RUNS] [ray-query|compute] [TIMESTEP]
//   (default 512, 5, ray-query, 0)
#include "renderer/mesh/progress.h"
#include "renderer/vk/gpu_marcher.h"

#include "shaders/march_counting.spv.h"
#include "shaders/march_counting_compute.spv.h"
#include "shaders/queries.spv.h"
#include "shaders/queries_compute.spv.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

using namespace sm;

namespace {

double median_integrate_ms(GpuMarcher& m, const Scene& scene, const FrameSettings& s, int runs) {
    render_gpu(m, scene, s);
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
        FrameTimes times;
        render_gpu(m, scene, s, &times);
        t.push_back(times.integrate_ms);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// Runs frames with another build of the march pipeline; returns the last one's march_stats.
std::vector<uint64_t> counted(GpuMarcher& m, const Scene& scene, const FrameSettings& s, const uint32_t* spirv, size_t bytes,
                              double* ms, int runs) {
    destroy_pipeline(*m.ctx, m.pipeline);
    m.pipeline = create_march_pipeline(*m.ctx, spirv, bytes, m.traversal == Traversal::RayQuery);
    *ms = median_integrate_ms(m, scene, s, runs);
    const uint* stats = static_cast<const uint*>(m.march_stats.mapped);
    return std::vector<uint64_t>(stats, stats + SM_STAT_COUNT);
}

// How full the SIMD groups were, as a percentage: lanes at work over the lanes they had.
double occupancy(uint64_t lanes, uint64_t slots) { return slots ? 100.0 * double(lanes) / double(slots) : 0.0; }

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: bench_march_profile FILE FIELD [SIZE] [RUNS] [ray-query|compute] [TIMESTEP]\n");
        return 1;
    }
    const uint size = argc > 3 ? uint(std::stoul(argv[3])) : 512;
    const int runs = argc > 4 ? std::stoi(argv[4]) : 5;
    const bool compute = argc > 5 && std::string(argv[5]) == "compute";
    Progress progress(false);
    LoadOptions load;
    load.values_field = argv[2];
    load.values_timestep = argc > 6 ? std::stoi(argv[6]) : 0;
    Dataset ds = load_dataset(argv[1], load, progress);
    const Field field = *std::find_if(ds.fields.begin(), ds.fields.end(), [&](const Field& f) { return f.name == argv[2]; });
    uint64_t cells = 0;
    for (const Cluster& c : ds.clusters) cells += c.cell_count();
    Scene scene = dataset_scene(std::move(ds));

    FrameSettings s = default_settings(scene.lo, scene.hi, cells, field.range[0], field.range[1]);
    s.width = s.height = size;

    VulkanContext ctx = create_context(false, pick_device(0, "").index);
    GpuMarcher m = create_gpu_marcher(ctx, scene, compute ? Traversal::Compute : Traversal::RayQuery);
    double frame_ms = median_integrate_ms(m, scene, s, runs);
    FrameSettings coarse = s;
    coarse.dt *= 10.0f;
    double coarse_ms = median_integrate_ms(m, scene, coarse, runs);
    double counting_ms = 0, queries_ms = 0;
    std::vector<uint64_t> marched =
        compute ? counted(m, scene, s, sm_march_counting_compute_spv, sizeof sm_march_counting_compute_spv, &counting_ms, 1)
                : counted(m, scene, s, sm_march_counting_spv, sizeof sm_march_counting_spv, &counting_ms, 1);
    const uint64_t steps = marched[SM_STAT_ELEMENT_STEPS];
    const uint64_t segments = (compute ? counted(m, scene, s, sm_queries_compute_spv, sizeof sm_queries_compute_spv, &queries_ms, runs)
                                       : counted(m, scene, s, sm_queries_spv, sizeof sm_queries_spv, &queries_ms, runs))[SM_STAT_ELEMENT_STEPS];
    std::printf("%s (%llu cells), %ux%u, %s, %s traversal, median of %d frames:\n", argv[1], (unsigned long long)cells, size,
                size, ctx.device_name.c_str(), traversal_name(m.traversal), runs);
    std::printf("  frame (integrate)           %9.1f ms\n", frame_ms);
    std::printf("  dt x 10                     %9.1f ms\n", coarse_ms);
    std::printf("  shell queries alone (floor) %9.1f ms  (%llu segments)\n", queries_ms, (unsigned long long)segments);
    std::printf("  element steps               %9llu     (%.1f per segment)\n", (unsigned long long)steps,
                segments ? double(steps) / double(segments) : 0.0);
    std::printf("  marching beyond the floor   %9.1f ns per element step\n", steps ? (frame_ms - queries_ms) * 1e6 / double(steps) : 0.0);
    std::printf("  samples                     %9llu     (%.1f per element step)\n", (unsigned long long)marched[SM_STAT_SAMPLES],
                steps ? double(marched[SM_STAT_SAMPLES]) / double(steps) : 0.0);
    std::printf("  SIMD lanes at work          %9.1f %%   in element steps, %.1f %% in samples\n",
                occupancy(steps, marched[SM_STAT_SIMD_STEPS]), occupancy(marched[SM_STAT_SAMPLES], marched[SM_STAT_SIMD_SAMPLES]));
    destroy_gpu_marcher(m);
    destroy_context(ctx);
    return 0;
}
