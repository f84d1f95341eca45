// The marcher on the CPU, from the same shaders/shared/ source as the GPU's: the reference the
// GPU images are tested against. Shell queries search the compute traversal's BVH
// (shaders/shared/bvh_search.h), with the code the device runs.
#pragma once

#include "renderer/frame.h"
#include "renderer/bvh.h"

namespace sm {

// bvh: build_shell_bvh(scene), made once for many frames.
FragmentLists render_cpu(const Scene& scene, const FrameSettings& settings, const ShellBvh& bvh);
// Builds the scene's BVH for this one frame.
FragmentLists render_cpu(const Scene& scene, const FrameSettings& settings);

// The field's gradient (its units per world unit) at x (less the scene's origin, as the cluster's
// points) inside element `index` of `type` in cluster `cluster`, as a lit sample finds it
// (sm_gradient, on the stored values): central differences over `step` world units.
glm::vec3 gradient_cpu(const Scene& scene, uint cluster, uint type, uint index, glm::vec3 x, float step);

// The fraction of the settings' light that reaches x (world units) through the volume, as a lit
// sample with --shadows in the element that contains x finds it (sm_light_reaching).
float shadow_cpu(const Scene& scene, const FrameSettings& settings, glm::vec3 x);

// The fraction of ambient light that reaches x (world units), seen along the unit direction d, as
// a lit sample with ambient occlusion in the element that contains x finds it (sm_light_reaching).
float occlusion_cpu(const Scene& scene, const FrameSettings& settings, glm::vec3 x, glm::vec3 d);

}  // namespace sm
