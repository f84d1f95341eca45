// `shellmarch info`: what a file holds and what the renderer would build from it.
#pragma once

#include "renderer/mesh/dataset.h"

namespace sm {

struct InfoOptions {
    std::string path;
    LoadOptions load;
    bool json = false;
    bool devices = false;  // --devices: the Vulkan devices instead of a file
    std::string device;    // --device, for --devices
    bool quiet = false;  // no progress on stderr
};

int run_info(const InfoOptions& options);

class MpiJob;

// `shellmarch info --devices [--device WANTED]`: every Vulkan device of rank 0's node, and the
// one each rank of this job takes (choose_device). Collective.
int run_device_list(const std::string& wanted, bool json, const MpiJob& job);

}  // namespace sm
