#include "app/info.h"

#include <CLI/CLI.hpp>

#include <cstdio>

int main(int argc, char** argv) {
    CLI::App app{"shellmarch: direct volume rendering of unstructured CFD meshes (tetrahedra, pyramids, wedges,\n"
                 "hexahedra) without resampling.\n\n"
                 "Reads .vtu, legacy .vtk unstructured grids, .pvtu (pieces become clusters), .vtm (blocks become\n"
                 "clusters), .pvd time series (one file per timestep, one topology) and Exodus II (.e, .ex2, .exo, .g).\n"
                 "Rendering (render, view) is not built yet; info shows what the renderer will build.",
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

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        if (*info_cmd) return sm::run_info(info);
    } catch (const sm::InputError& e) {
        std::fprintf(stderr, "shellmarch: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "shellmarch: internal error: %s\n", e.what());
        return 3;
    }
    return 0;
}
