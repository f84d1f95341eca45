// Which Vulkan device a rank renders on, and which shell traversal `auto` takes there: pure
// functions over described devices, so that the ranking is tested without the hardware
// (tests/unit/test_device_choice.cpp). describe_devices (renderer/vk/context.cpp) fills the
// descriptions from the driver.
#pragma once

#include "renderer/traversal.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sm {

// In the order devices are preferred; Other is VK_PHYSICAL_DEVICE_TYPE_OTHER.
enum class DeviceKind { Discrete, Integrated, Virtual, Other, Cpu };

struct DeviceDescription {
    uint32_t index = 0;   // in vkEnumeratePhysicalDevices' order, as --device INDEX names it
    std::string name;
    DeviceKind kind = DeviceKind::Cpu;
    std::string missing;  // what it lacks for the marcher (Vulkan 1.2, features, a compute queue); "" qualifies
    bool ray_query = false, pipeline = false;
    uint64_t memory = 0;  // its largest device-local heap, bytes
    std::array<uint8_t, 16> uuid{};  // VkPhysicalDeviceIDProperties::deviceUUID: the same device in another instance
};

const char* kind_name(DeviceKind kind);
// "ray-query, pipeline, compute": the traversals the device can run; "" when it does not qualify.
std::string traversals_text(const DeviceDescription& d);

// The qualifying devices' indices into `devices`, best first: by kind, then by traversal (ray
// queries, pipelines, compute only), then by memory; ties keep the driver's order.
std::vector<size_t> rank_devices(const std::vector<DeviceDescription>& devices);

// The device a rank takes, as an index into `devices`: the GPU numbered (node-local rank mod the
// node's qualifying GPUs), best first; a CPU device only where the node has no GPU. `wanted`
// (--device, else SHELLMARCH_DEVICE; "" for none) is an index, or a case-insensitive part of a
// name: the devices whose names contain it are shared out the same way. Throws VulkanError, with
// the list of devices, when none qualifies or `wanted` names none that does.
size_t choose_device(const std::vector<DeviceDescription>& devices, int local_rank, const std::string& wanted);

// What --traversal auto takes on d: compute on a CPU device, where ray queries run in software
// and the BVH searched in the compute shader is several times faster (docs: README, "Devices");
// ray queries on a GPU that has them; compute on a GPU with pipelines only (A100, H100), which
// have no ray-tracing cores either, until gpu-check.sh has measured the pipeline there.
Traversal auto_traversal(const DeviceDescription& d);

// One line per device: index, name, kind, traversals or what it lacks, memory.
std::string devices_text(const std::vector<DeviceDescription>& devices);

}  // namespace sm
