#include "renderer/mesh/progress.h"

#include <cstdio>
#include <unistd.h>

namespace sm {

Progress::Progress(bool enabled) : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() { done(); }

void Progress::stage(const std::string& name) {
    done();
    name_ = name;
    open_ = true;
    shown_percent_ = -1;
    start_ = std::chrono::steady_clock::now();
    update(0.0);
}

void Progress::update(double fraction) {
    if (!enabled_ || !open_ || !tty_) return;
    int percent = int(fraction * 100.0);
    if (percent == shown_percent_) return;
    shown_percent_ = percent;
    std::fprintf(stderr, "\r\033[K%s %3d%%", name_.c_str(), percent);
    std::fflush(stderr);
}

void Progress::done() {
    if (!open_) return;
    open_ = false;
    if (!enabled_) return;
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (tty_) {
        std::fprintf(stderr, "\r\033[K");
        if (seconds > 1.0) std::fprintf(stderr, "%s: %.1f s\n", name_.c_str(), seconds);
    } else if (seconds > 1.0) {
        std::fprintf(stderr, "%s: %.1f s\n", name_.c_str(), seconds);
    }
    std::fflush(stderr);
}

void Progress::warn(const std::string& message) {
    std::fprintf(stderr, "shellmarch: warning: %s\n", message.c_str());
}

}  // namespace sm
