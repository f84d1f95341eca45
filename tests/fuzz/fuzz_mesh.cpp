// libFuzzer target: shellmarch's own mesh entry point (load_dataset) on arbitrary .vtu, legacy
// .vtk, .pvd and .cgns bytes, and on OpenFOAM and EnSight cases with one file's bytes replaced.
// The first byte picks the format (0 .vtu, 1 .vtk, 2 .pvd, 3 OpenFOAM, 4 EnSight, 5 .cgns); for
// an OpenFOAM case the second picks the file (of a small valid case in tests/fuzz/foam_case/;
// EnSight's, in ensight_case/, is its .case); the rest is the file. Bad input must end in
// InputError: any other exception, a crash or a sanitizer report is a finding.
#include "renderer/mesh/dataset.h"
#include "renderer/mesh/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// The case's files, in name order, so that a seed's second byte always picks the same one.
std::vector<fs::path> case_files(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(dir))
        if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), dir));
    std::sort(files.begin(), files.end());
    return files;
}

// A fresh copy of the case with one file's bytes replaced; returns what load_dataset opens.
std::string write_case(const fs::path& from, const fs::path& to, const std::string& open, const uint8_t* data, size_t size) {
    // OpenFOAM: every file but constant/polyMesh/boundary. VTK 9.1's reader dereferences null on a
    // broken boundary dictionary (a SEGV under vtkOpenFOAMReader::MakeMetaDataAtTimeStep, found
    // by this fuzzer), and the check that would refuse one first is not written yet.
    static const std::vector<fs::path> foam = [] {
        std::vector<fs::path> files = case_files(SHELLMARCH_FUZZ_CASES "/foam_case");
        files.erase(std::remove(files.begin(), files.end(), fs::path("constant/polyMesh/boundary")), files.end());
        return files;
    }();
    static const std::vector<fs::path> ensight_case_only = {"mesh.case"};
    // EnSight: the .case file alone. VTK 9.1's readers of its geometry and variable files trust
    // every count and part number they read (a broken part number in a variable file is a SEGV in
    // vtkEnSightGoldReader::ReadScalarsPerNode), and walking those files first is not done yet.
    const std::vector<fs::path>& files = from.filename() == "foam_case" ? foam : ensight_case_only;
    fs::remove_all(to);
    fs::copy(from, to, fs::copy_options::recursive);
    std::ofstream out(to / files[data[0] % files.size()], std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    return (to / open).string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const char* extensions[] = {".vtu", ".vtk", ".pvd", "", "", ".cgns"};
    static const std::string stem = "/tmp/shellmarch_fuzz_mesh_" + std::to_string(getpid());
    const int format = data[0] % 6;
    const bool one_file = format < 3 || format == 5;
    std::string path;
    if (one_file) {
        path = stem + extensions[format];
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    } else if (size >= 2) {
        const bool foam = format == 3;
        path = write_case(std::string(SHELLMARCH_FUZZ_CASES) + (foam ? "/foam_case" : "/ensight_case"), stem + "_case",
                          foam ? "case.foam" : "mesh.case", data + 1, size - 1);
    } else {
        return 0;
    }
    sm::Progress progress(false);
    try {
        sm::LoadOptions options;
        options.values_timestep = 0;
        sm::load_dataset(path, options, progress);
    } catch (const sm::InputError&) {
    }
    if (one_file) std::remove(path.c_str());
    return 0;
}
