// Running the shellmarch binary as a user would, for the app tests: exit status, signal or
// timeout, and stdout and stderr kept apart, all shown when a check fails.
#pragma once

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace app_test {

namespace fs = std::filesystem;

struct RunResult {
    std::string command;
    bool exited = false;   // exited normally (not killed by a signal, not timed out)
    int code = -1;         // exit status when exited
    int signal = 0;        // the signal that killed it, if one did
    bool timed_out = false;
    std::string out, err;

    std::string status_text() const {
        if (timed_out) return "timed out (killed)";
        if (signal) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
        if (exited) return "exit status " + std::to_string(code);
        return "did not run";
    }
    // Everything a failing check should show.
    std::string describe() const {
        return "\n  command: SHELLMARCH_VALIDATION=1 " + command + "\n  result:  " + status_text() + "\n  stderr:\n" + err +
               (err.empty() || err.back() == '\n' ? "" : "\n") + "  (end of stderr)";
    }
};

inline std::string quote(const std::string& s) {
    if (!s.empty() && s.find_first_of(" \t'\"\\$&|;<>()*?") == std::string::npos) return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

inline std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline std::string temp_file(const char* tag) {
    std::string tmpl = (fs::temp_directory_path() / (std::string("shellmarch_test_") + tag + "_XXXXXX")).string();
    int fd = mkstemp(tmpl.data());
    if (fd < 0) throw std::runtime_error("mkstemp failed for " + tmpl);
    close(fd);
    return tmpl;
}

// Runs argv_s with the Vulkan validation layer on, stdin from /dev/null, stdout and stderr
// captured separately; it and everything it started are killed after timeout_s seconds. A
// nonzero address_space (bytes) caps its memory, so that a check of bounded memory that regresses
// fails instead of taking the machine's.
inline RunResult run_argv(std::vector<std::string> argv_s, int timeout_s, rlim_t address_space = 0) {
    RunResult r;
    for (const std::string& a : argv_s) r.command += (r.command.empty() ? "" : " ") + quote(a);

    std::string out_path = temp_file("out"), err_path = temp_file("err");
    std::vector<char*> argv;
    for (std::string& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);

    std::fflush(nullptr);
    pid_t pid = fork();
    if (pid < 0) {
        r.err = std::string("fork failed: ") + std::strerror(errno);
        return r;
    }
    if (pid == 0) {
        setpgid(0, 0);  // its own process group, so that a timeout also ends what it started
        int in = open("/dev/null", O_RDONLY);
        int out = open(out_path.c_str(), O_WRONLY | O_TRUNC);
        int err = open(err_path.c_str(), O_WRONLY | O_TRUNC);
        if (in < 0 || out < 0 || err < 0) _exit(126);
        const struct rlimit cap = {address_space, address_space};
        if (address_space && setrlimit(RLIMIT_AS, &cap) != 0) _exit(126);
        dup2(in, STDIN_FILENO);
        dup2(out, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        setenv("SHELLMARCH_VALIDATION", "1", 1);
        setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);  // the test machines run as root
        setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
        execv(argv[0], argv.data());
        std::fprintf(stderr, "exec %s: %s\n", argv[0], std::strerror(errno));
        _exit(127);
    }
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    int status = 0;
    for (;;) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) break;
        if (std::chrono::steady_clock::now() > deadline) {
            kill(-pid, SIGKILL);
            waitpid(pid, &status, 0);
            r.timed_out = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!r.timed_out) {
        if (WIFEXITED(status)) {
            r.exited = true;
            r.code = WEXITSTATUS(status);
        } else if (WIFSIGNALED(status)) {
            r.signal = WTERMSIG(status);
        }
    }
    r.out = slurp(out_path);
    r.err = slurp(err_path);
    if (r.timed_out) r.err += "\n[test: killed after " + std::to_string(timeout_s) + " s]\n";
    fs::remove(out_path);
    fs::remove(err_path);
    return r;
}

// `shellmarch ARGS...`.
inline RunResult run(const std::vector<std::string>& args, int timeout_s = 120, rlim_t address_space = 0) {
    std::vector<std::string> argv{SHELLMARCH_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_argv(argv, timeout_s, address_space);
}

#ifdef SHELLMARCH_MPIEXEC
// `mpirun -np RANKS shellmarch ARGS...`, more ranks than cores allowed, idle ranks yielding
// their core to the ranks that render.
inline RunResult run_mpi(int ranks, const std::vector<std::string>& args, int timeout_s = 180) {
    std::vector<std::string> argv{SHELLMARCH_MPIEXEC, "--oversubscribe", "--mca", "mpi_yield_when_idle", "1",
                                  "-np", std::to_string(ranks), SHELLMARCH_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_argv(argv, timeout_s);
}
#endif

inline ::testing::AssertionResult exits_with(const RunResult& r, int code) {
    if (r.exited && r.code == code) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "expected exit status " << code << r.describe();
}

inline std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

// Bad input: exit 1 (no signal, no hang) with shellmarch's error line, naming `what` (a file,
// an option), case aside.
inline ::testing::AssertionResult rejects(const RunResult& r, const std::string& what) {
    if (!(r.exited && r.code == 1)) return ::testing::AssertionFailure() << "expected exit status 1" << r.describe();
    if (r.err.find("shellmarch: error: ") == std::string::npos)
        return ::testing::AssertionFailure() << "stderr lacks 'shellmarch: error: '" << r.describe();
    if (lower(r.err).find(lower(what)) == std::string::npos)
        return ::testing::AssertionFailure() << "stderr does not name '" << what << "'" << r.describe();
    return ::testing::AssertionSuccess();
}

// A session file's JSON that renders the flange's T at 16x16: what a test breaks one key of.
inline nlohmann::json flange_session() {
    return {{"shellmarch_session", 1},
            {"camera", {{"eye", {0, 0, 1}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fovy_deg", 30}}},
            {"field", "T"},
            {"timestep", 0},
            {"size", {16, 16}},
            {"dt", 0.01},
            {"unit_distance", 0.01},
            {"fragments", "fixed:8:merge"},
            {"compositor", "deep"},
            {"background", {0, 0, 0}},
            {"opacity_scale", 1},
            {"transfer_functions", {{"T", {{"RGBPoints", {273, 0, 0, 1, 573, 1, 0, 0}}}}}}};
}

// A folder of the test's own, removed with everything in it when the test ends.
struct TempDir {
    fs::path path;
    TempDir() {
        std::string tmpl = (fs::temp_directory_path() / "shellmarch_app_test_XXXXXX").string();
        if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed for " + tmpl);
        path = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string operator/(const std::string& name) const { return (path / name).string(); }
};

}  // namespace app_test
