// How the GPU renderer finds each segment's shell entry and exit (--traversal), and how it finds
// the element of each sample (--sampler).
#pragma once

namespace sm {

// RayQuery: ray queries against a TLAS of per-cluster BLAS (VK_KHR_ray_query). Compute: a
// compute-shader search of a host-built BVH (shaders/shared/bvh.h), for devices without ray
// queries; the CPU reference searches it too. Auto: ray queries where the device has them.
enum class Traversal { Auto, RayQuery, Compute };

inline const char* traversal_name(Traversal t) {
    switch (t) {
        case Traversal::RayQuery: return "ray-query";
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
