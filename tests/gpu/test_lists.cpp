// The deep compositor's list passes on lavapipe (validation on) against their CPU twins:
// prefix sums against prefix_offsets, compaction against pack, compositing against
// composite_region, on sizes around the block size and on random lists with equal depths.
#include "mpi/compositor.h"
#include "renderer/vk/gpu_marcher.h"
#include "tests/gpu/render_check.h"

#include <gtest/gtest.h>

#include <random>

using namespace render_check;

namespace {

struct Device {
    VulkanContext ctx = create_context(true, pick_device(0, "").index);
    ListPasses passes = create_list_passes(ctx);
    ~Device() {
        destroy_list_passes(ctx, passes);
        destroy_context(ctx);
    }
};

Device& device() {
    static Device d;
    return d;
}

void expect_no_validation_errors() {
    EXPECT_EQ(uint32_t(*device().ctx.validation_errors), 0u) << "Vulkan validation errors (printed above)";
}

}  // namespace

TEST(DevicePrefixSum, EqualsPrefixOffsets) {
    std::mt19937 rng(7);
    const uint b = SM_BLOCK_SIZE * SM_SCAN_PER_INVOCATION;  // counts per block
    for (uint64_t n : {uint64_t(1), uint64_t(5), uint64_t(b - 1), uint64_t(b), uint64_t(b + 1), uint64_t(7 * b + 5),
                       uint64_t(b * b + 3)}) {  // the last needs three levels of block totals
        std::vector<uint> counts(n);
        for (uint& c : counts) c = rng() % 10;
        std::vector<uint> expected;
        prefix_offsets(counts, expected);
        std::vector<uint> got = prefix_sum_on_device(device().ctx, device().passes, counts);
        ASSERT_EQ(got.size(), n);
        for (uint64_t i = 0; i < n; ++i) ASSERT_EQ(got[i], expected[i]) << "n = " << n << ", element " << i;
    }
    expect_no_validation_errors();
}

TEST(DeviceCompaction, MarcherListsArePackedAsPackWouldPackTheReferences) {
    Loaded l = load(shared + "/flange/flange_010.vtu", "T");
    for (const char* mode : {"fixed:3:merge", "two-pass"}) {
        SCOPED_TRACE(mode);
        FrameSettings s = settings_for(l.scene, l.field, 40);
        s.list_mode = std::string(mode) == "two-pass" ? SM_LISTS_STORE : SM_LISTS_FIXED_MERGE;
        s.capacity = 3;
        GpuMarcher m = create_gpu_marcher(device().ctx, l.scene);
        FragmentLists gpu = render_gpu(m, l.scene, s);
        destroy_gpu_marcher(m);
        std::vector<uint> expected_offsets;
        uint64_t total = prefix_offsets(gpu.counts, expected_offsets);
        EXPECT_EQ(gpu.offsets, expected_offsets) << "offsets are the prefix sum of the counts";
        EXPECT_EQ(gpu.fragments.size(), total) << "no gaps";

        FragmentLists cpu = render_cpu(l.scene, s);
        SendBuffer packed = pack(cpu, make_regions(s.width, s.height, 1));
        ASSERT_EQ(gpu.counts, cpu.counts);
        ASSERT_EQ(gpu.fragments.size(), packed.fragments.size());
        for (size_t i = 0; i < packed.fragments.size(); ++i) {
            const Fragment &a = gpu.fragments[i], &b = packed.fragments[i];
            EXPECT_NEAR(a.depth, b.depth, 1e-4f * std::abs(b.depth)) << "fragment " << i;
            for (int k = 0; k < 4; ++k) ASSERT_NEAR(a.rgba[k], b.rgba[k], 1.0 / 255) << "fragment " << i << ", channel " << k;
        }
    }
    expect_no_validation_errors();
}

TEST(DeviceComposite, EqualsCompositeRegionOnRandomListsWithEqualDepths) {
    std::mt19937 rng(11);
    for (uint senders : {1u, 2u, 3u, 4u}) {
        const uint64_t pixels = 1000;  // not a multiple of the block size
        std::vector<uint> counts(senders * pixels);
        std::vector<Fragment> fragments;
        for (uint& c : counts) {
            c = rng() % 7;  // some pixels empty
            for (uint k = 0; k < c; ++k) {
                float a = float(rng() % 100) / 100.0f;
                glm::vec3 colour(float(rng() % 100) / 100.0f, float(rng() % 100) / 100.0f, float(rng() % 100) / 100.0f);
                fragments.push_back(Fragment{glm::vec4(colour * a, a), float(rng() % 4)});  // many equal depths
            }
        }
        // Stored sender by sender, pixel by pixel, as the exchange receives them; at 0.9 many
        // pixels stop before their last fragment.
        for (float termination : {1.0f, 0.9f}) {
            std::vector<glm::vec4> expected = composite_region(senders, pixels, counts, fragments, termination);
            std::vector<glm::vec4> got =
                composite_on_device(device().ctx, device().passes, senders, pixels, counts, fragments, termination);
            ASSERT_EQ(got.size(), pixels);
            for (uint64_t p = 0; p < pixels; ++p)
                for (int k = 0; k < 4; ++k)
                    ASSERT_NEAR(got[p][k], expected[p][k], 1e-6)
                        << senders << " senders, termination " << termination << ", pixel " << p << ", channel " << k;
        }
    }
    expect_no_validation_errors();
}

TEST(DeviceComposite, OneListEqualsTheLocalComposite) {
    Loaded l = load(shared + "/flange/partitioned/flange_p4.pvd", "T", {}, 30);
    FrameSettings s = settings_for(l.scene, l.field, 40);
    FragmentLists lists = render_cpu(l.scene, s);
    std::vector<glm::vec4> expected = composite(lists);
    SendBuffer tight = pack(lists, make_regions(s.width, s.height, 1));  // the reference's two-pass lists have gaps
    std::vector<glm::vec4> got =
        composite_on_device(device().ctx, device().passes, 1, tight.counts.size(), tight.counts, tight.fragments, lists.termination);
    Difference d = compare(expected, got);
    EXPECT_GT(d.covered, 0.1);
    EXPECT_LE(d.max, 1e-6) << describe(d, expected, got, s.width);
    expect_no_validation_errors();
}

TEST(DeviceMemory, AFrameThatFitsNoLimitIsRefusedWithWhatToDo) {
    // The device's own limits: lavapipe allocates 2 GiB at once and has one heap of the host's
    // memory, so only the first check can be reached through a real frame (test_render_cli).
    const VulkanContext& real = device().ctx;
    ASSERT_GT(real.max_allocation, 0u);
    ASSERT_GE(real.largest_heap, real.max_allocation);
    EXPECT_NO_THROW(check_device_fits(real, real.max_allocation, real.largest_heap, "a frame"));
    VulkanContext small;
    small.device_name = "a small device";
    small.max_allocation = 1 << 20;
    small.largest_heap = 4 << 20;
    auto refusal = [&](VkDeviceSize largest, VkDeviceSize total) {
        try {
            check_device_fits(small, largest, total, "a 9x9 frame");
        } catch (const VulkanError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(refusal(1 << 20, 4 << 20), "");
    std::string one = refusal((1 << 20) + 1, 2 << 20), all = refusal(1 << 20, (4 << 20) + 1);
    EXPECT_NE(one.find("a 9x9 frame needs a buffer of 2 MiB, more than a small device allocates at once (1 MiB)"), std::string::npos) << one;
    EXPECT_NE(all.find("a 9x9 frame needs 5 MiB of device memory, more than a small device's largest memory heap (4 MiB)"), std::string::npos)
        << all;
    for (const std::string& m : {one, all}) EXPECT_NE(m.find("--fragments two-pass"), std::string::npos) << m;
}
