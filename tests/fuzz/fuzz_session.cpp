// libFuzzer target: a session file as view and render --session read it. Bad input must end in
// InputError.
#include "app/session_file.h"
#include "renderer/mesh/dataset.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = "/tmp/shellmarch_fuzz_session_" + std::to_string(getpid()) + ".json";
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        sm::read_session_file(path);
    } catch (const sm::InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
