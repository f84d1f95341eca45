#include "app/info.h"
#include "app/render.h"
#include "mpi/exchange.h"
#include "renderer/vk/context.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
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
int run_render_job(const sm::RenderOptions& options, int& argc, char**& argv) {
    sm::MpiJob job(&argc, &argv);
    try {
        return sm::run_render(options, job);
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

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"shellmarch: direct volume rendering of unstructured CFD meshes (tetrahedra, pyramids, wedges,\n"
                 "hexahedra) without resampling.\n\n"
                 "Reads .vtu, legacy .vtk unstructured grids, .pvtu (pieces become clusters), .vtm (blocks become\n"
                 "clusters), .pvd time series (one file per timestep, one topology) and Exodus II (.e, .ex2, .exo, .g).\n\n"
                 "Under mpirun -np N, render spreads the clusters over ranks 1..N-1 and composites their fragments\n"
                 "in true depth order on screen regions (the deep compositor); rank 0 surveys the mesh, assigns the\n"
                 "clusters, and writes the frame. The interactive viewer (view) is not built yet.",
                 "shellmarch"};
    app.require_subcommand(1);

    sm::InfoOptions info;
    CLI::App* info_cmd = app.add_subcommand(
        "info", "Print clusters, cell counts per type, points, fields and their ranges, timesteps, shell faces,\n"
                "non-manifold and degenerate counts, and the memory report.");
    info_cmd->add_option("FILE", info.path, "mesh file")->required();
    info_cmd->add_flag("--json", info.json, "print one JSON object instead of text");
    info_cmd->add_option("--field", info.load.field, "report only this field; an error if the file lacks it");
    info_cmd->add_option("--cluster-array", info.load.cluster_array,
                         "cell array of partition ids: each piece splits into one cluster per value");
    info_cmd->add_option("--partition", info.load.partition, "split each piece into N clusters with METIS")
        ->check(CLI::PositiveNumber);
    info_cmd->add_flag("-q,--quiet", info.quiet, "no progress on stderr");

    sm::RenderOptions render;
    CLI::App* render_cmd = app.add_subcommand(
        "render", "Render one frame headless with the Vulkan ray-query marcher, on one rank or under mpirun on N.");
    render_cmd->add_option("FILE", render.path, "mesh file")->required();
    render_cmd->add_option("--field", render.field, "field to render (default: the first)");
    render_cmd->add_option("--timestep", render.timestep, "timestep, from 0")->check(CLI::NonNegativeNumber);
    render_cmd->add_option("--size", render.size, "image size WxH")->capture_default_str();
    render_cmd->add_option("--camera", render.camera,
                           "ex,ey,ez:lx,ly,lz:ux,uy,uz:fovy (eye, look-at, up, vertical field of view in degrees); "
                           "default frames the bounds");
    render_cmd->add_option("--tf", render.tf, "ParaView colour-map JSON (RGBPoints, Points in data units); "
                                              "default cool to warm with a linear opacity ramp over the field's range");
    render_cmd->add_option("--tf-range", render.tf_range, "lo,hi: rescale the transfer function onto this range");
    render_cmd->add_option("--dt", render.dt, "sample spacing in world units (default: bounds diagonal / 500)");
    render_cmd->add_option("--unit-distance", render.unit_distance,
                           "opacity unit distance in world units (default: the average cell size)");
    render_cmd->add_option("--background", render.background, "r,g,b for --out, 0 to 1")->capture_default_str();
    render_cmd->add_option("--fragments", render.fragments, "two-pass, or fixed:K:drop|merge")->capture_default_str();
    render_cmd->add_option("--out", render.out, "PNG, RGB over the background");
    render_cmd->add_option("--out-raw", render.out_raw, "float32 RGBA premultiplied, row-major from the top row, no background");
    render_cmd->add_option("--stats", render.stats,
                           "JSON with frame timings (integrate, compact, exchange, composite, gather), fragments and bytes "
                           "exchanged per rank, memory report and device");
    render_cmd->add_option("--compositor", render.compositor,
                           "deep (every fragment in depth order), or single (one fragment per rank and pixel, as "
                           "IceT: wrong where clusters interlock)")
        ->capture_default_str();
    render_cmd->add_option("--error-heatmap", render.error_heatmap,
                           "PNG of the per-pixel L2 difference between the deep and single-fragment images");
    render_cmd->add_option("--heatmap", render.heatmap,
                           "folder for fragment-count images: fragments_rankR.png per rank and fragments_all.png");
    render_cmd->add_option("--cluster-array", render.load.cluster_array, "cell array of partition ids: one cluster per value");
    render_cmd->add_option("--partition", render.load.partition, "split each piece into N clusters with METIS")
        ->check(CLI::PositiveNumber);
    render_cmd->add_flag("--reference", render.reference, "use the CPU reference marcher (slow; for testing)");
    render_cmd->add_flag("-q,--quiet", render.quiet, "no progress on stderr");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    if (*render_cmd) return run_render_job(render, argc, argv);
    try {
        return sm::run_info(info);
    } catch (...) {
        std::string message;
        int code = describe(std::current_exception(), message);
        std::fprintf(stderr, "shellmarch: %s\n", message.c_str());
        return code;
    }
}
