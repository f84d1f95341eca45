// Random viewer scripts (issue 35): a list of UI actions that read_script accepts and that the
// viewer can run on the dataset described, for the soak (bench/soak.sh) and the fuzz target
// fuzz_view_actions, which both draw them from here so that they test the same scripts.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sm {

struct ScriptDataset {
    std::vector<std::string> fields;
    std::vector<std::array<double, 2>> ranges;  // each field's data range
    int timesteps = 1;
    bool one_rank = true;  // lighting, shadows and occlusion only then: they need the whole mesh
    std::string dir;       // where sessions, transfer functions and screenshots go and come back from
};

// A choice from 0 to n - 1 (n > 0): a seeded generator's, or the fuzzer's bytes.
using Pick = std::function<uint32_t(uint32_t n)>;

// `actions` random actions, one a line, starting with a wait-frame (screenshot needs a frame
// shown) and, at one rank, a lit frame, and with a wait-frame at least every fourth action, so that frames are really rendered.
std::string random_script(const ScriptDataset& d, size_t actions, const Pick& pick);

}  // namespace sm
