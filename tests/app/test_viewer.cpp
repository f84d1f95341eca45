// `shellmarch view` under Xvfb on lavapipe with validation on, at 1 and 3 ranks: real mouse and
// key events (xdotool) and a --script of UI actions; the volume shows, an orbit, a transfer
// function change and a timestep change each show in the pixels; `render --session` of the saved
// session equals the viewer's last full-resolution frame; Escape ends every rank with 0.
#include "tests/app/run_binary.h"

#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include <future>

using namespace app_test;

namespace {

const std::string flange = SHELLMARCH_DATA "/flange/flange.pvd";

// An X server of the test's own, on a display number nobody holds.
// The pid in display n's lock file, as the X server writes it; -1 without one.
pid_t lock_pid(int n) {
    std::ifstream in("/tmp/.X" + std::to_string(n) + "-lock");
    long pid = -1;
    in >> pid;
    return in ? pid_t(pid) : -1;
}

struct Xvfb {
    pid_t pid = -1;
    std::string display;
    Xvfb() {
        for (int n = 90 + getpid() % 64; n < 250; ++n) {
            std::string name = ":" + std::to_string(n);
            if (fs::exists("/tmp/.X" + std::to_string(n) + "-lock")) continue;
            pid = fork();
            if (pid == 0) {
                int null = open("/dev/null", O_RDWR);
                dup2(null, STDOUT_FILENO);
                dup2(null, STDERR_FILENO);
                execlp("Xvfb", "Xvfb", name.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp", (char*)nullptr);
                _exit(127);
            }
            for (int i = 0; i < 200; ++i) {
                // The display is ours only when its lock names our Xvfb: another test's that took
                // the number first has a socket too, and ours then exits.
                if (fs::exists("/tmp/.X11-unix/X" + std::to_string(n)) && lock_pid(n) == pid) {
                    display = name;
                    return;
                }
                if (waitpid(pid, nullptr, WNOHANG) == pid) break;
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
            }
            kill(pid, SIGKILL);
            waitpid(pid, nullptr, 0);
            pid = -1;
        }
        throw std::runtime_error("could not start Xvfb (Debian package xvfb)");
    }
    ~Xvfb() {
        if (pid > 0) {
            kill(pid, SIGTERM);
            waitpid(pid, nullptr, 0);
        }
    }
};

struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;
};

Image read_png(const std::string& path) {
    Image im;
    int n = 0;
    uint8_t* data = stbi_load(path.c_str(), &im.width, &im.height, &n, 3);
    if (!data) return im;
    im.rgb.assign(data, data + size_t(im.width) * im.height * 3);
    stbi_image_free(data);
    return im;
}

// Mean and largest per-channel difference, in 1/255.
struct Difference {
    double mean = 0;
    int most = 0;
};
Difference difference(const Image& a, const Image& b) {
    Difference d;
    if (a.rgb.size() != b.rgb.size() || a.rgb.empty()) return {1e9, 255};
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        int x = std::abs(int(a.rgb[i]) - int(b.rgb[i]));
        d.mean += x;
        d.most = std::max(d.most, x);
    }
    d.mean /= double(a.rgb.size());
    return d;
}

// The share of pixels that differ from the first pixel (the background) by more than 10/255.
double covered(const Image& im) {
    size_t n = 0, pixels = size_t(im.width) * im.height;
    for (size_t p = 0; p < pixels; ++p)
        for (int k = 0; k < 3; ++k)
            if (std::abs(int(im.rgb[3 * p + k]) - int(im.rgb[k])) > 10) {
                ++n;
                break;
            }
    return pixels ? double(n) / double(pixels) : 0.0;
}

bool wait_for_file(const std::string& path, std::future<RunResult>& viewer, int seconds) {
    for (int i = 0; i < seconds * 20; ++i) {
        if (fs::exists(path)) return true;
        if (viewer.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready) return fs::exists(path);
    }
    return false;
}

RunResult xdotool(const std::vector<std::string>& args) {
    std::vector<std::string> argv{"/usr/bin/xdotool"};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_argv(argv, 60);
}

void drive_viewer(int ranks) {
    Xvfb x;
    setenv("DISPLAY", x.display.c_str(), 1);
    TempDir dir;
    std::ofstream(dir / "script.txt") << "wait-frame\n"
                                         "screenshot " << dir / "a.png" << "\n"
                                         "wait-orbit 120\n"
                                         "sleep 0.5\n"
                                         "wait-frame\n"
                                         "screenshot " << dir / "b.png" << "\n"
                                         "preset Inferno (matplotlib)\n"
                                         "opacity-scale 4\n"
                                         "wait-frame\n"
                                         "screenshot " << dir / "c.png" << "\n"
                                         "timestep 3\n"
                                         "wait-frame\n"
                                         "screenshot " << dir / "d.png" << "\n"
                                         "save-session " << dir / "session.json" << "\n"
                                         "capture " << dir / "window.png" << "\n";
    std::vector<std::string> args{"view", flange, "--field", "T", "--timestep", "10", "--size", "640x480",
                                  "--script", dir / "script.txt", "--stats", dir / "stats.json"};
    if (ranks > 1) args.insert(args.end(), {"--partition", "4"});
    std::future<RunResult> viewer = std::async(std::launch::async, [&] { return ranks > 1 ? run_mpi(ranks, args, 600) : run(args, 600); });

    ASSERT_TRUE(wait_for_file(dir / "a.png", viewer, 300)) << "no first frame";
    RunResult found = xdotool({"search", "--sync", "--name", "^shellmarch - flange.pvd$"});
    ASSERT_TRUE(exits_with(found, 0));
    std::string window = found.out.substr(0, found.out.find('\n'));
    // A left drag over the image, away from the panel on the left: the camera orbits.
    RunResult drag = xdotool({"mousemove", "--window", window, "470", "240", "sleep", "0.3", "mousedown", "1", "sleep", "0.3",
                              "mousemove", "--window", window, "520", "250", "sleep", "0.3", "mousemove", "--window", window,
                              "580", "260", "sleep", "0.3", "mouseup", "1"});
    ASSERT_TRUE(exits_with(drag, 0));
    ASSERT_TRUE(wait_for_file(dir / "window.png", viewer, 300)) << "the script did not finish";
    ASSERT_TRUE(exits_with(xdotool({"mousemove", "--window", window, "500", "300", "key", "Escape"}), 0));
    RunResult r = viewer.get();
    ASSERT_TRUE(exits_with(r, 0));

    Image a = read_png(dir / "a.png"), b = read_png(dir / "b.png"), c = read_png(dir / "c.png"), d = read_png(dir / "d.png");
    EXPECT_EQ(a.width, 640 - 240) << "the frame fills the window right of the panel";
    EXPECT_EQ(a.height, 480);
    EXPECT_GT(covered(a), 0.05) << "the volume should fill a good part of the first frame";
    Difference orbit = difference(a, b), tf = difference(b, c), step = difference(c, d);
    EXPECT_GT(orbit.mean, 1.0) << "the drag should turn the view";
    EXPECT_GT(tf.mean, 1.0) << "the preset and opacity scale should show";
    EXPECT_GT(step.mean, 0.2) << "timestep 10 -> 3 should show";
    EXPECT_GT(step.most, 20);

    // The saved session, headless, at the other rank count too: the same frame within 1/255.
    for (int n : {1, 3}) {
        std::vector<std::string> again{"render", flange, "--session", dir / "session.json", "--out", dir / "again.png", "-q"};
        if (ranks > 1) again.insert(again.end(), {"--partition", "4"});
        RunResult headless = n > 1 ? run_mpi(n, again) : run(again);
        ASSERT_TRUE(exits_with(headless, 0));
        Difference same = difference(read_png(dir / "again.png"), d);
        EXPECT_LE(same.most, 1) << n << " ranks: render --session differs from the viewer's frame (mean " << same.mean << ")";
    }

    nlohmann::json stats = nlohmann::json::parse(slurp(dir / "stats.json"));
    bool reduced = false, full = false;
    for (const auto& f : stats["frames"]) {
        reduced = reduced || f["level"].get<int>() > 0;
        full = full || f["level"].get<int>() == 0;
        EXPECT_GT(f["frame_ms"].get<double>(), 0.0);
    }
    EXPECT_TRUE(reduced) << "frames while the camera moves are reduced";
    EXPECT_TRUE(full);
    EXPECT_EQ(stats["ranks"].get<int>(), ranks);
    // The window capture, UI included, for the README.
    if (ranks == 1) fs::copy_file(dir / "window.png", SHELLMARCH_BUILD "/viewer_flange.png", fs::copy_options::overwrite_existing);
}

TEST(Viewer, OneRank) { drive_viewer(1); }
TEST(Viewer, ThreeRanks) { drive_viewer(3); }

TEST(Viewer, ShadingIsToggledSavedAndRenderedHeadlessAlike) {
    Xvfb x;
    setenv("DISPLAY", x.display.c_str(), 1);
    TempDir dir;
    std::ofstream(dir / "script.txt") << "wait-frame\n"
                                         "screenshot " << dir / "plain.png" << "\n"
                                         "shading phong\n"
                                         "wait-frame\n"
                                         "screenshot " << dir / "lit.png" << "\n"
                                         "light 1,2,0.5\n"
                                         "shadows on\n"
                                         "ao 4\n"
                                         "shadow-step 2\n"
                                         "wait-frame\n"
                                         "screenshot " << dir / "shadowed.png" << "\n"
                                         "save-session " << dir / "session.json" << "\n"
                                         "quit\n";
    RunResult r = run({"view", flange, "--size", "400x240", "--script", dir / "script.txt"}, 600);
    ASSERT_TRUE(exits_with(r, 0));
    Image plain = read_png(dir / "plain.png"), lit = read_png(dir / "lit.png"), shadowed = read_png(dir / "shadowed.png");
    EXPECT_GT(difference(plain, lit).mean, 1.0) << "shading phong should show";
    EXPECT_GT(difference(lit, shadowed).mean, 1.0) << "shadows on and ao 4 should show";
    nlohmann::json session = nlohmann::json::parse(slurp(dir / "session.json"));
    EXPECT_EQ(session["shading"]["model"], "phong") << session.dump(2);
    EXPECT_EQ(session["shading"]["shadows"], true) << session.dump(2);
    EXPECT_EQ(session["shading"]["ao_rays"], 4) << session.dump(2);
    EXPECT_EQ(session["shading"]["shadow_step"], 2.0) << session.dump(2);
    RunResult headless = run({"render", flange, "--session", dir / "session.json", "--out", dir / "again.png", "-q"}, 600);
    ASSERT_TRUE(exits_with(headless, 0));
    Difference same = difference(read_png(dir / "again.png"), shadowed);
    EXPECT_LE(same.most, 1) << "render --session differs from the viewer's shadowed frame (mean " << same.mean << ")";
}

TEST(Viewer, NoDisplayIsAClearError) {
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    RunResult r = run({"view", flange});
    EXPECT_TRUE(rejects(r, "no display"));
}

// A display number that no X server holds: no lock file, no socket.
std::string unreachable_display() {
    for (int n = 300; n < 1000; ++n)
        if (!fs::exists("/tmp/.X" + std::to_string(n) + "-lock") && !fs::exists("/tmp/.X11-unix/X" + std::to_string(n)))
            return ":" + std::to_string(n);
    throw std::runtime_error("every display number from :300 to :999 is taken");
}

// A display that does not answer is found before the mesh loads (a missing mesh would be said
// first otherwise), and at three ranks it ends the whole job with its message once, exit 1.
TEST(Viewer, AnUnreachableDisplayIsRefusedBeforeLoading) {
    const std::string display = unreachable_display();
    setenv("DISPLAY", display.c_str(), 1);
    const std::string what = "cannot open display '" + display + "'";
    EXPECT_TRUE(rejects(run({"view", "/nonexistent/mesh.vtu"}, 60), what));
    RunResult r = run_mpi(3, {"view", flange, "--partition", "4", "-q"}, 60);
    EXPECT_TRUE(rejects(r, what));
    EXPECT_EQ(r.err.find(what), r.err.rfind(what)) << "said more than once" << r.describe();
}

// view --session names a mistake in the file by its key, as render --session does, before it
// needs a display.
TEST(Viewer, ASessionsMistakeNamesTheFileAndTheKey) {
    unsetenv("DISPLAY");
    TempDir dir;
    nlohmann::json s = flange_session();
    s["camera"]["look_at"] = s["camera"]["eye"];
    std::ofstream(dir / "s.json") << s.dump(2);
    EXPECT_TRUE(rejects(run({"view", flange, "--session", dir / "s.json"}, 60), dir / "s.json" + ": \"camera\": the eye"));
}

TEST(Viewer, BadScriptsAreRejectedBeforeLoading) {
    TempDir dir;
    std::ofstream(dir / "bad.txt") << "wait-frame\norbit 10\n";
    RunResult r = run({"view", flange, "--script", dir / "bad.txt"});
    EXPECT_TRUE(rejects(r, "bad.txt:2"));
    std::ofstream(dir / "unknown.txt") << "fly away\n";
    EXPECT_TRUE(rejects(run({"view", flange, "--script", dir / "unknown.txt"}), "unknown action 'fly'"));
}

// `view` of the flange with a script that fails once the window is up, at 1 or 3 ranks. The
// timeout turns a job that hangs instead of ending into a failure.
RunResult run_failing_script(int ranks, const TempDir& dir, const std::string& script) {
    std::ofstream(dir / "script.txt") << script;
    std::vector<std::string> args{"view", flange, "--size", "400x200", "--script", dir / "script.txt", "-q"};
    if (ranks > 1) args.insert(args.end(), {"--partition", "4"});
    return ranks > 1 ? run_mpi(ranks, args, 60) : run(args, 60);
}

TEST(Viewer, AScriptErrorAtRunTimeEndsEveryRankWithItsMessage) {
    Xvfb x;
    setenv("DISPLAY", x.display.c_str(), 1);
    TempDir dir;
    std::ofstream(dir / "broken.json") << "[{\"RGBPoints\": [0, 1";
    for (int ranks : {1, 3}) {
        EXPECT_TRUE(rejects(run_failing_script(ranks, dir, "wait-frame\nfield nothere\nquit\n"), "no field 'nothere'")) << ranks << " ranks";
        EXPECT_TRUE(rejects(run_failing_script(ranks, dir, "import-tf " + dir / "broken.json" + "\nquit\n"), "broken.json"))
            << ranks << " ranks";
    }
}

TEST(Viewer, ATimestepBeyondTheLastIsAScriptError) {
    Xvfb x;
    setenv("DISPLAY", x.display.c_str(), 1);
    TempDir dir;
    for (int ranks : {1, 3}) {
        RunResult r = run_failing_script(ranks, dir, "wait-frame\ntimestep 11\nquit\n");
        EXPECT_TRUE(rejects(r, dir / "script.txt" + ":2: timestep: expected a whole number")) << ranks << " ranks";
        EXPECT_TRUE(rejects(r, "0 to 10")) << ranks << " ranks";
    }
}

TEST(Viewer, ExportTfThatCannotBeWrittenIsAScriptError) {
    Xvfb x;
    setenv("DISPLAY", x.display.c_str(), 1);
    TempDir dir;
    EXPECT_TRUE(rejects(run_failing_script(1, dir, "export-tf /dev/full\nquit\n"),
                        "/dev/full: cannot write the transfer function: the disk is full"));
    EXPECT_TRUE(rejects(run_failing_script(1, dir, "export-tf " + dir / "gone/tf.json" + "\nquit\n"),
                        "the folder " + dir / "gone" + " does not exist"));
}

// An action that reads or writes a file and fails at run time names the script's file and line,
// as read_script names a line it refuses, at one rank and at three.
TEST(Viewer, FileActionsThatFailAtRunTimeNameTheScriptLine) {
    Xvfb x;
    setenv("DISPLAY", x.display.c_str(), 1);
    TempDir dir;
    std::ofstream(dir / "broken.json") << "[{\"RGBPoints\": [0, 1";
    const std::string at = dir / "script.txt" + ":2: ";
    const std::vector<std::pair<std::string, std::string>> failures{
        {"export-tf /dev/full", "export-tf: /dev/full: cannot write the transfer function: the disk is full"},
        {"screenshot /dev/full", "screenshot: /dev/full: cannot write the screenshot: the disk is full"},
        {"save-session /dev/full", "save-session: /dev/full: cannot write the session file: the disk is full"},
        {"capture /dev/full", "capture: /dev/full: cannot write the capture: the disk is full"},
        {"load-session " + dir / "none.json", "load-session: " + dir / "none.json" + ": no such file"},
        {"import-tf " + dir / "broken.json", "import-tf: " + dir / "broken.json" + ": not valid JSON"},
    };
    for (const auto& [line, what] : failures)
        EXPECT_TRUE(rejects(run_failing_script(1, dir, "wait-frame\n" + line + "\nquit\n"), at + what)) << line;
    for (size_t i : {0, 1})
        EXPECT_TRUE(rejects(run_failing_script(3, dir, "wait-frame\n" + failures[i].first + "\nquit\n"), at + failures[i].second))
            << failures[i].first << " at 3 ranks";
}

}  // namespace
