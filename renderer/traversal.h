// How the GPU marcher finds each segment's shell entry and exit (--traversal).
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

}  // namespace sm
