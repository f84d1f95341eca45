// How the GPU renderer finds each segment's shell entry and exit (--traversal), and how it finds
// the element of each sample (--sampler).
#pragma once

namespace sm {

// RayQuery: ray queries against a TLAS of per-cluster BLAS (VK_KHR_ray_query). Pipeline: the
// same queries as traces from a ray-generation shader (VK_KHR_ray_tracing_pipeline), for GPUs
// with pipelines but no ray queries (A100, H100). Compute: a compute-shader search of a
// host-built BVH (shaders/shared/bvh_nodes.h), for any Vulkan 1.2 device; the CPU reference searches
// it too. Auto: what fits the device (auto_traversal, renderer/vk/device_choice.h).
enum class Traversal { Auto, RayQuery, Pipeline, Compute };

inline const char* traversal_name(Traversal t) {
    switch (t) {
        case Traversal::RayQuery: return "ray-query";
        case Traversal::Pipeline: return "pipeline";
        case Traversal::Compute: return "compute";
        case Traversal::Auto: break;
    }
    return "auto";
}

// March: element to element from the shell (the thesis' method). PointQuery: each sample located
// on its own in a BVH of element boxes (shaders/shared/point_query.h), the baseline it beats.
enum class Sampler { March, PointQuery };

inline const char* sampler_name(Sampler s) { return s == Sampler::PointQuery ? "point-query" : "march"; }

}  // namespace sm
