// The compositor's list passes on the Vulkan device against their CPU twins, on random lists of
// a frame's size: the exclusive prefix sum (scan.comp vs prefix_offsets) and the compositing of
// a region from several senders (scan.comp + composite.comp vs composite_region). Each timing is
// the median of 7 runs and includes uploading the inputs and reading the result back, as a
// frame does.
//
//   build/bench_list_passes [PIXELS] [SENDERS] [FRAGMENTS_PER_PIXEL]   (default 262144 4 1)
#include "mpi/compositor.h"
#include "renderer/vk/lists.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>

using namespace sm;

template <class F>
double median_ms(F&& f) {
    std::vector<double> t;
    for (int i = 0; i < 7; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        f();
        t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

int main(int argc, char** argv) {
    uint64_t pixels = argc > 1 ? std::stoull(argv[1]) : 262144;
    uint senders = argc > 2 ? uint(std::stoul(argv[2])) : 4;
    double mean = argc > 3 ? std::stod(argv[3]) : 1.0;
    VulkanContext ctx = create_context(false, pick_device(0, "").index);
    ListPasses passes = create_list_passes(ctx);
    std::mt19937 rng(1);
    std::poisson_distribution<uint> per_pixel(mean / senders);
    std::vector<uint> counts(senders * pixels);
    std::vector<Fragment> fragments;
    for (uint& c : counts) {
        c = per_pixel(rng);
        for (uint k = 0; k < c; ++k) fragments.push_back(Fragment{glm::vec4(0.1f), float(rng() % 1000)});
    }
    std::vector<uint> offsets;
    double scan_cpu = median_ms([&] { prefix_offsets(counts, offsets); });
    double scan_gpu = median_ms([&] { prefix_sum_on_device(ctx, passes, counts); });
    // Termination 1: every fragment is blended, the most a region's compositing can take.
    double comp_cpu = median_ms([&] { composite_region(senders, pixels, counts, fragments, 1.0f); });
    double comp_gpu = median_ms([&] { composite_on_device(ctx, passes, senders, pixels, counts, fragments, 1.0f); });
    std::printf("%s, %llu pixels x %u senders, %zu fragments\n", ctx.device_name.c_str(), (unsigned long long)pixels, senders,
                fragments.size());
    std::printf("| pass | device | CPU twin | device / CPU |\n|---|---|---|---|\n");
    std::printf("| prefix sum of %zu counts | %.1f ms | %.1f ms | %.1f |\n", counts.size(), scan_gpu, scan_cpu, scan_gpu / scan_cpu);
    std::printf("| compositing the region | %.1f ms | %.1f ms | %.1f |\n", comp_gpu, comp_cpu, comp_gpu / comp_cpu);
    destroy_list_passes(ctx, passes);
    destroy_context(ctx);
}
