// The marcher on the CPU, from the same shaders/shared/ source as the GPU's: the reference the
// GPU images are tested against. Shell queries are brute force over every shell triangle.
#pragma once

#include "renderer/frame.h"

namespace sm {

FragmentLists render_cpu(const Scene& scene, const FrameSettings& settings);

}  // namespace sm
