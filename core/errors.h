// The two errors every layer may throw, so that no layer includes another for them.
#pragma once

#include <stdexcept>

namespace sm {

// A problem with the user's input. The message names the file and says what is wrong.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A mistake in the command line: every rank finds it alike, before any rank waits for another, or
// rank 0 finds it in the loaded mesh and lets the workers go first.
struct OptionError : InputError {
    using InputError::InputError;
};

}  // namespace sm
