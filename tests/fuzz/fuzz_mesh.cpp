// libFuzzer target: shellmarch's own mesh entry point (load_dataset) on arbitrary .vtu, legacy
// .vtk and .pvd bytes. The first byte picks the format; the rest is the file. Bad input must end
// in InputError: any other exception, a crash or a sanitizer report is a finding.
#include "renderer/mesh/dataset.h"
#include "renderer/mesh/progress.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const char* extensions[] = {".vtu", ".vtk", ".pvd"};
    static const std::string stem = "/tmp/shellmarch_fuzz_mesh_" + std::to_string(getpid());
    const std::string path = stem + extensions[data[0] % 3];
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    sm::Progress progress(false);
    try {
        sm::LoadOptions options;
        options.values_timestep = 0;
        sm::load_dataset(path, options, progress);
    } catch (const sm::InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
