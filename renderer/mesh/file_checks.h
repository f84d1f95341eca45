// Checks of a VTK file's own claims (counts, sizes, offsets) against its bytes, made before VTK's
// readers trust them: broken claims made the readers crash or allocate gigabytes (found by
// tests/fuzz/fuzz_mesh). .vtu, legacy .vtk, EnSight's .case and Fluent's .cas and .dat are
// checked; other formats pass (CGNS files are walked by cgns_checks.h).
#pragma once

#include "renderer/mesh/vtk_io.h"

#include <string>

namespace sm {

// Throws InputError naming the file and the claim that its bytes cannot hold.
void check_claimed_sizes(const std::string& path, Format format);

}  // namespace sm
