// The device ranking and the per-rank choice (renderer/vk/device_choice.h) over described
// devices: the nodes shellmarch meets, which this machine (lavapipe alone) cannot show.
#include "renderer/vk/context.h"

#include <gtest/gtest.h>

namespace sm {
namespace {

constexpr uint64_t GiB = 1ull << 30;

DeviceDescription device(uint32_t index, const std::string& name, DeviceKind kind, bool ray_query, bool pipeline, uint64_t memory) {
    DeviceDescription d;
    d.index = index;
    d.name = name;
    d.kind = kind;
    d.ray_query = ray_query;
    d.pipeline = pipeline;
    d.memory = memory;
    return d;
}

DeviceDescription lavapipe(uint32_t index) { return device(index, "llvmpipe (LLVM 15.0.6, 256 bits)", DeviceKind::Cpu, true, true, 23 * GiB); }
DeviceDescription a100(uint32_t index) { return device(index, "NVIDIA A100-SXM4-80GB", DeviceKind::Discrete, false, true, 80 * GiB); }
DeviceDescription rtx(uint32_t index) { return device(index, "NVIDIA GeForce RTX 4090", DeviceKind::Discrete, true, true, 24 * GiB); }

std::string names(const std::vector<DeviceDescription>& devices, const std::vector<size_t>& order) {
    std::string s;
    for (size_t i : order) s += devices[i].name + "; ";
    return s;
}

TEST(DeviceChoice, AGpuWithPipelinesOnlyIsTakenBeforeLavapipeWithRayQueries) {
    // Mesa beside the NVIDIA driver: lavapipe has ray queries, the A100 has pipelines only, and
    // the first device with the best ray tracing was lavapipe.
    const std::vector<DeviceDescription> node = {lavapipe(0), a100(1)};
    EXPECT_EQ(choose_device(node, 0, ""), 1u);
    EXPECT_EQ(auto_traversal(node[1]), Traversal::Compute) << "no ray queries and no ray-tracing cores on an A100";
}

TEST(DeviceChoice, AnRtxTakesRayQueriesAndLavapipeTakesCompute) {
    const std::vector<DeviceDescription> node = {lavapipe(0), rtx(1)};
    EXPECT_EQ(choose_device(node, 0, ""), 1u);
    EXPECT_EQ(auto_traversal(node[1]), Traversal::RayQuery);
    EXPECT_EQ(auto_traversal(node[0]), Traversal::Compute) << "ray queries run in software on a CPU device";
    const std::vector<DeviceDescription> alone = {lavapipe(0)};
    EXPECT_EQ(choose_device(alone, 0, ""), 0u) << "a CPU device where the node has no GPU";
    EXPECT_EQ(choose_device(alone, 5, ""), 0u) << "every rank of such a node shares it";
}

TEST(DeviceChoice, TwoGpusAreSharedOutOverFourRanksByNodeLocalRank) {
    const std::vector<DeviceDescription> node = {lavapipe(0), a100(1), a100(2)};
    std::vector<size_t> taken;
    for (int local = 0; local < 4; ++local) taken.push_back(choose_device(node, local, ""));
    EXPECT_EQ(taken, (std::vector<size_t>{1, 2, 1, 2}));
}

TEST(DeviceChoice, DevicesRankByKindThenTraversalThenMemory) {
    const std::vector<DeviceDescription> devices = {
        lavapipe(0),
        device(1, "integrated with ray queries", DeviceKind::Integrated, true, true, 8 * GiB),
        device(2, "discrete, compute only, 48 GiB", DeviceKind::Discrete, false, false, 48 * GiB),
        a100(3),
        device(4, "discrete, pipelines, 40 GiB", DeviceKind::Discrete, false, true, 40 * GiB),
        rtx(5),
        device(6, "virtual", DeviceKind::Virtual, true, true, 16 * GiB),
    };
    std::vector<size_t> order = rank_devices(devices);
    EXPECT_EQ(order, (std::vector<size_t>{5, 3, 4, 2, 1, 6, 0})) << names(devices, order);
}

TEST(DeviceChoice, ADeviceThatDoesNotQualifyIsNeverTaken) {
    DeviceDescription old = rtx(0);
    old.missing = "Vulkan 1.2";
    const std::vector<DeviceDescription> node = {old, lavapipe(1)};
    EXPECT_EQ(rank_devices(node), (std::vector<size_t>{1}));
    EXPECT_EQ(choose_device(node, 0, ""), 1u) << "the CPU device, since the only GPU cannot render";
    EXPECT_EQ(traversals_text(old), "");
    try {
        choose_device(node, 0, "0");
        FAIL() << "a device that cannot render was taken";
    } catch (const VulkanError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot render: it lacks Vulkan 1.2"), std::string::npos) << e.what();
    }
    old.missing = "shaderInt64";
    try {
        choose_device({old}, 0, "");
        FAIL() << "no device qualifies, yet one was taken";
    } catch (const VulkanError& e) {
        EXPECT_NE(std::string(e.what()).find("no Vulkan device can run the marcher"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("lacks shaderInt64"), std::string::npos) << "the list says what each lacks: " << e.what();
    }
}

TEST(DeviceChoice, TheOverrideTakesAnIndexOrAPartOfANameAndSharesOutTheDevicesItNames) {
    const std::vector<DeviceDescription> node = {lavapipe(0), a100(1), a100(2), rtx(3)};
    EXPECT_EQ(choose_device(node, 3, "0"), 0u) << "an index is taken by every rank, a CPU device too";
    EXPECT_EQ(choose_device(node, 0, "rtx"), 3u);
    EXPECT_EQ(choose_device(node, 0, "a100"), 1u);
    EXPECT_EQ(choose_device(node, 1, "A100"), 2u) << "the ranks of a node share the devices that the name matches";
    EXPECT_EQ(choose_device(node, 2, "a100"), 1u);
    EXPECT_EQ(choose_device(node, 0, "llvmpipe"), 0u);
    for (const char* wanted : {"4", "quadro"}) {
        try {
            choose_device(node, 0, wanted);
            FAIL() << wanted << " named a device";
        } catch (const VulkanError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("the devices here are:"), std::string::npos) << what;
            EXPECT_NE(what.find("  1: NVIDIA A100-SXM4-80GB (discrete GPU, 80.0 GiB): traversals pipeline, compute"), std::string::npos) << what;
            EXPECT_NE(what.find("  0: llvmpipe (LLVM 15.0.6, 256 bits) (CPU, 23.0 GiB): traversals ray-query, pipeline, compute"),
                      std::string::npos)
                << what;
        }
    }
}

}  // namespace
}  // namespace sm
