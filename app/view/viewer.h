// `shellmarch view`: the interactive viewer. Rank 0 opens the window; every rank serves the
// session's requests until the window closes.
#pragma once

#include "renderer/mesh/dataset.h"
#include "renderer/traversal.h"

namespace sm {

class MpiJob;

struct ViewOptions {
    std::string path;
    LoadOptions load;
    std::string field;            // default: the first field
    int timestep = 0;
    std::string size = "1024x640";  // the window's, in screen pixels
    std::string session;          // a session file to start from
    std::string script;           // UI actions (app/view/script.h)
    std::string stats;            // JSON of every frame shown, written at exit
    bool reference = false;
    Traversal traversal = Traversal::Auto;
    Sampler sampler = Sampler::March;
    std::string device;           // --device, as render's
    bool no_prefetch = false;
    bool quiet = false;
};

int run_view(const ViewOptions& options, const MpiJob& job);

}  // namespace sm
