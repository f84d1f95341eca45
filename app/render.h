// `shellmarch render`: one headless frame, a movie or an orbit, on one rank or, under mpirun, on N.
#pragma once

#include "app/options.h"

namespace sm {

class MpiJob;

int run_render(const RenderOptions& options, const MpiJob& job);

}  // namespace sm
