#include "app/info.h"
#include "app/render.h"
#include "app/view/viewer.h"
#include "core/errors.h"
#include "mpi/exchange.h"
#include "renderer/mesh/vtk_io.h"
#include "renderer/vk/context.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>

namespace {

// The exit status and the message for an exception that ends a command.
int describe(const std::exception_ptr& error, std::string& message) {
    try {
        std::rethrow_exception(error);
    } catch (const sm::InputError& e) {
        message = std::string("error: ") + e.what();
        return 1;
    } catch (const sm::VulkanError& e) {
        message = std::string("Vulkan error: ") + e.what();
        return 2;
    } catch (const std::exception& e) {
        message = std::string("internal error: ") + e.what();
        return 3;
    }
}

// Under mpirun, a rank that fails ends the whole job (the others may be waiting for it in a
// collective); a mistake in the options is found by every rank alike and reported once.
template <class Run>
int run_job(const Run& run, int& argc, char**& argv) {
    sm::MpiJob job(&argc, &argv);
    try {
        return run(job);
    } catch (const sm::OptionError& e) {
        if (job.rank == 0) std::fprintf(stderr, "shellmarch: error: %s\n", e.what());
        return 1;
    } catch (...) {
        std::string message;
        int code = describe(std::current_exception(), message);
        if (job.size > 1) sm::abort_job(job, code, message);
        std::fprintf(stderr, "shellmarch: %s\n", message.c_str());
        return code;
    }
}

// Whole numbers from least, with a message that says so: CLI11's range checks print their upper
// bound in 300 digits.
CLI::Validator whole_from(int least) {
    return CLI::Validator(
        [least](std::string& text) -> std::string {
            bool digits = !text.empty() && text.size() < 10 && text.find_first_not_of("0123456789") == std::string::npos;
            if (digits && std::stoi(text) >= least) return "";
            return "expected a whole number from " + std::to_string(least) + ", got '" + text + "'";
        },
        "INT>=" + std::to_string(least));
}

// Options whose text becomes a typed value as CLI11 reads it (app/options.h). The first mistake
// is kept and thrown once MPI is up, so that every rank ends alike and rank 0 alone says it, as
// for the mistakes that only the options together show.
struct Typed {
    CLI::App* command;
    std::string& mistake;
    template <class T = std::string, class Set>
    CLI::Option* add(const std::string& name, Set set, const std::string& help) {
        std::string& first = mistake;
        return command->add_option_function<T>(
            name,
            [set, &first](const T& value) {
                try {
                    set(value);
                } catch (const sm::InputError& e) {
                    if (first.empty()) first = e.what();
                }
            },
            help);
    }
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"shellmarch: direct volume rendering of unstructured CFD meshes (tetrahedra, pyramids, wedges,\n"
                 "hexahedra) without resampling.\n\n"
                 "Reads .vtu, legacy .vtk unstructured grids, .pvtu (pieces become clusters), .vtm (blocks become\n"
                 "clusters), .pvd time series (one file per timestep, one topology), Exodus II (.e, .ex2, .exo, .g),\n"
                 "EnSight Gold (.case: parts become clusters), OpenFOAM cases (a .foam file or the case directory:\n"
                 "processor directories become clusters), CGNS (.cgns: unstructured zones become clusters) and Fluent\n"
                 "(.cas with its .dat: cell zones become clusters).\n\n"
                 "Under mpirun -np N, render spreads the clusters over ranks 1..N-1 and composites their fragments\n"
                 "in true depth order on screen regions (the deep compositor); rank 0 surveys the mesh, assigns the\n"
                 "clusters, and writes the frame; view does the same for a window on rank 0.",
                 "shellmarch"};
    app.require_subcommand(1);

    sm::InfoOptions info;
    CLI::App* info_cmd = app.add_subcommand(
        "info", "Print clusters, cell counts per type, points, fields and their ranges, timesteps, shell faces,\n"
                "non-manifold and degenerate counts, and the memory report; or, with --devices instead of a FILE,\n"
                "the Vulkan devices and the one each rank takes.");
    info_cmd->add_option("FILE", info.path, "mesh file, or an OpenFOAM case directory (not with --devices)");
    info_cmd->add_flag("--json", info.json, "print one JSON object instead of text");
    info_cmd->add_flag("--devices", info.devices,
                       "list the Vulkan devices (type, traversals, memory) and the one each rank of this job takes "
                       "(run it under mpirun to see a job's ranks)");
    info_cmd->add_option("--field", info.load.field, "report only this field; an error if the file lacks it");
    info_cmd->add_option("--cluster-array", info.load.cluster_array,
                         "cell array of partition ids: each piece splits into one cluster per value");
    info_cmd->add_option("--partition", info.load.partition, "split each piece into N clusters with METIS")
        ->check(whole_from(1));
    info_cmd->add_flag("-q,--quiet", info.quiet, "no progress on stderr");

    const std::map<std::string, sm::Traversal> traversals = {
        {"auto", sm::Traversal::Auto},
        {"ray-query", sm::Traversal::RayQuery},
        {"pipeline", sm::Traversal::Pipeline},
        {"compute", sm::Traversal::Compute}};
    auto add_sampler = [](CLI::App* command, sm::Sampler& into) {
        command
            ->add_option_function<std::string>(
                "--sampler", [&into](const std::string& name) { into = name == "point-query" ? sm::Sampler::PointQuery : sm::Sampler::March; },
                "how each sample finds its element: march (element to element from the shell, the default) or "
                "point-query (each sample located on its own in a BVH of element boxes: the baseline the method beats; "
                "no --reference)")
            ->check(CLI::IsMember({"march", "point-query"}));
    };
    auto add_device = [](CLI::App* command, std::string& into) {
        command
            ->add_option("--device", into,
                         "INDEX or NAME: the Vulkan device to render on, as info --devices lists them (a NAME is any part of "
                         "one, case-insensitive; ranks on a node share the devices it matches). Default: the node-local "
                         "rank's GPU, best first (discrete, integrated, virtual; ray queries, pipelines; memory), a CPU "
                         "device only on a node without a GPU")
            ->envname("SHELLMARCH_DEVICE");
    };
    add_device(info_cmd, info.device);
    auto add_traversal = [&](CLI::App* command, sm::Traversal& into) {
        command
            ->add_option_function<std::string>(
                "--traversal", [&traversals, &into](const std::string& name) { into = traversals.at(name); },
                "how shell entries and exits are found: ray-query (VK_KHR_ray_query), pipeline (the same queries traced "
                "from a ray-generation shader, VK_KHR_ray_tracing_pipeline), compute (a BVH searched in a compute shader: "
                "any Vulkan 1.2 device), or auto: compute on a CPU device such as lavapipe, ray-query on a GPU that has "
                "ray queries, compute on one with pipelines only (A100, H100); default auto")
            ->check(CLI::IsMember({"auto", "ray-query", "pipeline", "compute"}));
    };
    auto add_foam_case = [](CLI::App* command, sm::LoadOptions& into) {
        command
            ->add_option_function<std::string>(
                "--case",
                [&into](const std::string& name) {
                    into.foam_case = name == "reconstructed" ? sm::FoamCase::Reconstructed : sm::FoamCase::Decomposed;
                },
                "an OpenFOAM case: decomposed (the default: each processor directory a cluster, each rank reading only "
                "its own) or reconstructed (the case directory's own mesh and times)")
            ->check(CLI::IsMember({"decomposed", "reconstructed"}));
    };
    add_foam_case(info_cmd, info.load);
    sm::RenderOptions render;
    std::string mistake;  // the first option that did not parse, thrown once MPI is up
    Typed rt{nullptr, mistake};
    CLI::App* render_cmd = app.add_subcommand(
        "render", "Render one frame headless with the Vulkan marcher, on one rank or under mpirun on N.");
    rt.command = render_cmd;
    sm::FrameChoices& frame = render.frame;
    sm::Shading& shading = render.frame.shading;
    render_cmd->add_option("FILE", render.session.path, "mesh file, or an OpenFOAM case directory")->required();
    render_cmd->add_option("--field", render.session.load.values_field, "field to render (default: the first)");
    render_cmd->add_option("--timestep", render.session.load.values_timestep, "timestep, from 0")->check(whole_from(0));
    rt.add("--timesteps", [&](const std::string& t) { render.timesteps = sm::parse_timesteps(t, "--timesteps"); },
           "a:b[:step]: a movie in one session, one PNG per timestep from a to b (both included) to --out, "
           "whose %d or %0Nd becomes the timestep; the next step is read while one renders");
    render_cmd->add_flag_callback("--no-prefetch", [&] { render.session.prefetch = false; },
                                  "--timesteps: read each timestep only when it is shown");
    rt.add<int>("--orbit", [&](int n) {
        if (n < 1 || n > 100000) throw sm::InputError("--orbit: expected 1 to 100000 frames");
        render.orbit = n;
    }, "N frames in one session, the camera turning 360/N degrees about the look-at point (around its "
       "up vector) between frames; --stats gets one entry per frame, --out (if given) needs a %d");
    rt.add("--size", [&](const std::string& t) { sm::parse_size(t, frame.width, frame.height, "--size"); }, "image size WxH")
        ->default_str("512x512");
    rt.add("--camera", [&](const std::string& t) { frame.camera = sm::parse_camera(t, "--camera"); },
           "ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy (eye, look-at, up, vertical field of view in degrees); "
           "default frames the bounds");
    rt.add("--tf", [&](const std::string& t) { frame.tf = sm::read_transfer_function(t); },
           "ParaView colour-map JSON (RGBPoints, Points in data units); "
           "default cool to warm with a linear opacity ramp over the field's range");
    rt.add("--tf-range", [&](const std::string& t) { frame.tf_range = sm::parse_tf_range(t, "--tf-range"); },
           "lo,hi: rescale the transfer function onto this range");
    rt.add<double>("--dt", [&](double x) { frame.dt = sm::checked_length(x, "--dt"); },
                   "sample spacing in world units (default: bounds diagonal / 500)");
    rt.add<double>("--unit-distance", [&](double x) { frame.unit_distance = sm::checked_length(x, "--unit-distance"); },
                   "opacity unit distance in world units (default: the average cell size)");
    rt.add("--background", [&](const std::string& t) { frame.background = sm::parse_background(t, "--background"); },
           "r,g,b for --out, 0 to 1")
        ->default_str("0,0,0");
    rt.add("--fragments", [&](const std::string& t) { frame.fragments = sm::parse_fragments(t, "--fragments"); },
           "two-pass, or fixed:K:drop|merge")
        ->default_str("fixed:8:merge");
    rt.add("--shading", [&](const std::string& t) { shading.model = sm::parse_shading_model(t, "--shading"); },
           "none (emission and absorption), or phong: each sample lit with the field's gradient as its normal, "
           "by central differences marched through the mesh (thesis 3.4.1); one rank only")
        ->default_str("none");
    rt.add("--phong", [&](const std::string& t) { sm::parse_phong(t, shading, "--phong"); },
           "ambient,diffuse,specular,shininess for --shading phong; weights 0 to 1")
        ->default_str("0.3,0.7,0.2,10");
    rt.add("--light", [&](const std::string& t) { sm::parse_light(t, shading, "--light"); },
           "headlight, x,y,z: the world direction toward a directional light, or point:x,y,z: a point "
           "light's position, world units; for --shading phong and --shadows")
        ->default_str("headlight");
    render_cmd->add_flag("--shadows", shading.shadows,
                         "volumetric shadows: each sample gets only the light that the volume lets through to it, "
                         "marched from it toward the light through the mesh (thesis 3.4.2); one rank only");
    rt.add<int>("--ao", [&](int n) { shading.ao_rays = sm::checked_ao_rays(n, "--ao"); },
                "ambient occlusion with N rays per sample, 1 to 64, over the hemisphere toward the eye "
                "(thesis 3.4.3); one rank only");
    rt.add<double>("--ao-radius", [&](double x) { shading.ao_radius = sm::checked_length(x, "--ao-radius"); },
                   "the occlusion rays' length in world units (default: a 20th of the bounds' diagonal)");
    rt.add<double>("--shadow-step", [&](double f) { shading.shadow_step = sm::checked_shadow_step(f, "--shadow-step"); },
                   "shadow and occlusion rays sample every F dt, 1 to 64 (default 1), each sample with the opacity "
                   "of that spacing: F times fewer samples, coarser shadows");
    render_cmd->add_option("--out", render.out, "PNG, RGB over the background");
    render_cmd->add_option("--out-raw", render.out_raw, "float32 RGBA premultiplied, row-major from the top row, no background");
    render_cmd->add_option("--stats", render.stats,
                           "JSON with frame timings (integrate, compact, exchange, composite, gather), fragments and bytes "
                           "exchanged per rank, memory report and device");
    rt.add("--compositor", [&](const std::string& t) { frame.compositor = sm::parse_compositor(t, "--compositor"); },
           "deep (every fragment in depth order), or single (one fragment per rank and pixel, as "
           "IceT: wrong where clusters interlock)")
        ->default_str("deep");
    render_cmd->add_option("--error-heatmap", render.error_heatmap,
                           "PNG of the per-pixel L2 difference between the deep and single-fragment images");
    render_cmd->add_option("--heatmap", render.heatmap,
                           "folder for fragment-count images: fragments_rankR.png per rank and fragments_all.png");
    render_cmd->add_option("--cluster-array", render.session.load.cluster_array, "cell array of partition ids: one cluster per value");
    render_cmd->add_option("--partition", render.session.load.partition, "split each piece into N clusters with METIS")
        ->check(whole_from(1));
    add_foam_case(render_cmd, render.session.load);
    CLI::Option* session = render_cmd->add_option(
        "--session", render.session_file,
        "a session file saved by view: its camera, field, timestep, transfer function and settings, at any rank count");
    for (const char* o : {"--field", "--timestep", "--size", "--camera", "--tf", "--tf-range", "--dt", "--unit-distance",
                          "--background", "--fragments", "--compositor", "--shading", "--phong", "--light", "--shadows", "--ao", "--ao-radius",
                          "--shadow-step"})
        session->excludes(render_cmd->get_option(o));
    add_traversal(render_cmd, render.session.traversal);
    add_device(render_cmd, render.session.device);
    add_sampler(render_cmd, render.session.sampler);
    render_cmd->add_flag("--reference", render.session.reference, "use the CPU reference marcher (slow; for testing)");
    render_cmd->add_flag("-q,--quiet", render.session.quiet, "no progress on stderr");

    sm::ViewOptions view;
    CLI::App* view_cmd = app.add_subcommand(
        "view", "Open the interactive viewer on rank 0 (a GLFW window with Dear ImGui); under mpirun -np N the other\n"
                "ranks render their clusters for it. Mouse: left drag orbits, right or middle drag (or shift+left) pans,\n"
                "the wheel zooms. Keys: left/right arrow step the timestep, space plays, R resets the view, Escape quits.");
    Typed vt{view_cmd, mistake};
    view_cmd->add_option("FILE", view.session.path, "mesh file, or an OpenFOAM case directory")->required();
    view_cmd->add_option("--field", view.session.load.values_field, "field to show first (default: the first)");
    view_cmd->add_option("--timestep", view.session.load.values_timestep, "timestep to show first, from 0")->check(whole_from(0));
    vt.add("--size", [&](const std::string& t) { sm::parse_window_size(t, view.width, view.height, "--size"); },
           "window size WxH in screen pixels")
        ->default_str("1024x640");
    view_cmd->add_option("--session", view.session_file, "start from a session file saved by the viewer");
    view_cmd->add_option("--script", view.script,
                         "UI actions, one per line, run while the window is live (see docs/cli.md: wait-frame, orbit, "
                         "preset, timestep, screenshot, save-session, quit, ...)");
    view_cmd->add_option("--stats", view.stats,
                         "JSON written at exit: one entry per frame shown (frame_ms, level, integrate/exchange/composite ms, "
                         "fragments) and every timestep change's wait");
    view_cmd->add_option("--cluster-array", view.session.load.cluster_array, "cell array of partition ids: one cluster per value");
    view_cmd->add_option("--partition", view.session.load.partition, "split each piece into N clusters with METIS")
        ->check(whole_from(1));
    add_foam_case(view_cmd, view.session.load);
    view_cmd->add_flag_callback("--no-prefetch", [&] { view.session.prefetch = false; }, "read each timestep only when it is shown");
    add_traversal(view_cmd, view.session.traversal);
    add_device(view_cmd, view.session.device);
    add_sampler(view_cmd, view.session.sampler);
    view_cmd->add_flag("--reference", view.session.reference, "use the CPU reference marcher (slow; for testing)");
    view_cmd->add_flag("-q,--quiet", view.session.quiet, "no progress on stderr");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // Before MPI_Init: under mpirun every rank parses alike, and only the first speaks. --help
        // exits 0, any mistake 1 (CLI11's own codes are 100 and up). The job's status is the first
        // rank's: another rank that exited non-zero first would have mpirun abort the job, and
        // with it the first rank before its message was out.
        const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
        if (rank && std::string(rank) != "0") return 0;
        app.exit(e);
        return e.get_exit_code() == int(CLI::ExitCodes::Success) ? 0 : 1;
    }
    auto checked = [&](auto run) {
        return [&, run](const sm::MpiJob& job) {
            if (!mistake.empty()) throw sm::OptionError(mistake);
            return run(job);
        };
    };
    if (*render_cmd) return run_job(checked([&](const sm::MpiJob& job) { return sm::run_render(render, job); }), argc, argv);
    if (*view_cmd) return run_job(checked([&](const sm::MpiJob& job) { return sm::run_view(view, job); }), argc, argv);
    if (info.devices != info.path.empty()) {
        std::fprintf(stderr, "shellmarch: error: info takes a FILE or --devices%s\n", info.devices ? ", not both" : "");
        return 1;
    }
    if (info.devices)
        return run_job([&](const sm::MpiJob& job) { return sm::run_device_list(info.device, info.json, job); }, argc, argv);
    try {
        return sm::run_info(info);
    } catch (...) {
        std::string message;
        int code = describe(std::current_exception(), message);
        std::fprintf(stderr, "shellmarch: %s\n", message.c_str());
        return code;
    }
}
