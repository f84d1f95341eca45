#include "renderer/vk/device_choice.h"

#include "renderer/vk/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

namespace sm {

const char* kind_name(DeviceKind kind) {
    switch (kind) {
        case DeviceKind::Discrete: return "discrete GPU";
        case DeviceKind::Integrated: return "integrated GPU";
        case DeviceKind::Virtual: return "virtual GPU";
        case DeviceKind::Other: return "other";
        case DeviceKind::Cpu: break;
    }
    return "CPU";
}

std::string traversals_text(const DeviceDescription& d) {
    if (!d.missing.empty()) return "";
    return std::string(d.ray_query ? "ray-query, " : "") + (d.pipeline ? "pipeline, " : "") + "compute";
}

std::vector<size_t> rank_devices(const std::vector<DeviceDescription>& devices) {
    std::vector<size_t> order;
    for (size_t i = 0; i < devices.size(); ++i)
        if (devices[i].missing.empty()) order.push_back(i);
    auto traversal = [](const DeviceDescription& d) { return d.ray_query ? 0 : d.pipeline ? 1 : 2; };
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        const DeviceDescription &x = devices[a], &y = devices[b];
        if (x.kind != y.kind) return x.kind < y.kind;
        if (traversal(x) != traversal(y)) return traversal(x) < traversal(y);
        return x.memory > y.memory;
    });
    return order;
}

std::string devices_text(const std::vector<DeviceDescription>& devices) {
    if (devices.empty()) return "  no Vulkan device at all\n";
    std::string text;
    for (const DeviceDescription& d : devices) {
        char memory[32];
        std::snprintf(memory, sizeof memory, "%.1f GiB", double(d.memory) / double(1ull << 30));
        text += "  " + std::to_string(d.index) + ": " + d.name + " (" + kind_name(d.kind) + ", " + memory + "): " +
                (d.missing.empty() ? "traversals " + traversals_text(d) : "cannot render, lacks " + d.missing) + "\n";
    }
    return text;
}

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool is_index(const std::string& s) { return !s.empty() && s.size() < 10 && s.find_first_not_of("0123456789") == std::string::npos; }

[[noreturn]] void refuse(const std::string& why, const std::vector<DeviceDescription>& devices) {
    std::string list = devices_text(devices);
    list.pop_back();  // the message's own end of line follows
    throw VulkanError(why + "; the devices here are:\n" + list);
}

}  // namespace

size_t choose_device(const std::vector<DeviceDescription>& devices, int local_rank, const std::string& wanted) {
    const std::vector<size_t> ranked = rank_devices(devices);
    if (ranked.empty()) refuse("no Vulkan device can run the marcher", devices);
    std::vector<size_t> pool;
    if (is_index(wanted)) {
        auto it = std::find_if(devices.begin(), devices.end(), [&](const DeviceDescription& d) { return d.index == std::stoul(wanted); });
        if (it == devices.end()) refuse("device " + wanted + " is not there", devices);
        if (!it->missing.empty()) refuse("device " + wanted + " (" + it->name + ") cannot render: it lacks " + it->missing, devices);
        return size_t(it - devices.begin());
    }
    if (!wanted.empty()) {
        for (size_t i : ranked)
            if (lower(devices[i].name).find(lower(wanted)) != std::string::npos) pool.push_back(i);
        if (pool.empty()) refuse("no device that can render is named like '" + wanted + "'", devices);
    } else {
        for (size_t i : ranked)
            if (devices[i].kind != DeviceKind::Cpu) pool.push_back(i);
        if (pool.empty()) return ranked.front();  // no GPU on this node
    }
    return pool[size_t(std::max(local_rank, 0)) % pool.size()];
}

Traversal auto_traversal(const DeviceDescription& d) {
    if (d.kind == DeviceKind::Cpu) return Traversal::Compute;
    return d.ray_query ? Traversal::RayQuery : Traversal::Compute;
}

}  // namespace sm
