// `shellmarch info`: what a file holds and what the renderer would build from it.
#pragma once

#include "renderer/mesh/dataset.h"

namespace sm {

struct InfoOptions {
    std::string path;
    LoadOptions load;
    bool json = false;
    bool quiet = false;  // no progress on stderr
};

int run_info(const InfoOptions& options);

}  // namespace sm
