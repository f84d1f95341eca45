// libFuzzer target: a transfer-function JSON as --tf reads it (parse_json's nesting bound, then
// ParaView's colour-map fields). Bad input must end in InputError.
#include "renderer/mesh/dataset.h"
#include "core/text_file.h"
#include "renderer/transfer_function.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    try {
        sm::TransferFunction tf = sm::parse_transfer_function(sm::parse_json(text, "fuzz.json"), "fuzz.json");
        sm::tabulate(tf);
    } catch (const sm::InputError&) {
    }
    return 0;
}
