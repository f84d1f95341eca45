// `shellmarch view`: the interactive viewer. Rank 0 opens the window; every rank serves the
// session's requests until the window closes.
#pragma once

#include "app/options.h"

namespace sm {

class MpiJob;

int run_view(const ViewOptions& options, const MpiJob& job);

}  // namespace sm
