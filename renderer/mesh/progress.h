// Progress of long loads, on stderr: a live percentage on a terminal, and in a log one line for
// each stage that took longer than a second.
#pragma once

#include <chrono>
#include <string>

namespace sm {

class Progress {
public:
    explicit Progress(bool enabled);
    ~Progress();
    void stage(const std::string& name);   // ends the previous stage
    void update(double fraction);          // 0..1 through the current stage
    void done();                           // ends the current stage
    static void warn(const std::string& message);

private:
    bool enabled_;
    bool tty_;
    bool open_ = false;
    int shown_percent_ = -1;
    std::string name_;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace sm
