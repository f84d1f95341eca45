// What the tests of a file format share (test_openfoam, test_solver_formats): `shellmarch render`
// of one field at one timestep to a raw image at a frame's settings, VTK's read of the same file
// merged into one grid, and the image checked against the VTK oracle on that grid.
#pragma once

#include "tests/app/run_binary.h"
#include "tests/gpu/render_check.h"

#include <vtkAppendFilter.h>
#include <vtkCompositeDataIterator.h>
#include <vtkMultiBlockDataSet.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

namespace reader_checks {

using namespace app_test;
using namespace render_check;

inline std::string number(double x) {
    char t[32];
    std::snprintf(t, sizeof t, "%.9g", x);
    return t;
}

inline std::string camera_arg(const CameraPose& v) {
    auto triple = [](glm::dvec3 p) { return number(p.x) + "," + number(p.y) + "," + number(p.z); };
    return triple(v.eye) + ":" + triple(v.look) + ":" + triple(v.up) + ":" + number(v.fovy_deg);
}

// `render PATH` of FIELD at TIMESTEP with the frame's camera, size, dt and unit distance, two-pass
// fragments, to the raw image RAW.
inline std::vector<std::string> render_args(const std::string& path, const std::string& field, size_t timestep, const FrameSettings& s,
                                            const std::string& raw, std::vector<std::string> extra = {}) {
    std::vector<std::string> a{"render", path, "--field", field, "--timestep", std::to_string(timestep),
                               "--size", std::to_string(s.width) + "x" + std::to_string(s.height), "--camera", camera_arg(s.view),
                               "--dt", number(s.dt), "--unit-distance", number(s.unit_distance), "--fragments", "two-pass",
                               "--out-raw", raw, "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

// The unstructured-grid leaves of a reader's multiblock output, each as leaf() makes it (the leaf
// itself by default), appended into one grid.
inline vtkSmartPointer<vtkUnstructuredGrid> merged_leaves(vtkDataObject* output,
                                                          const std::function<vtkSmartPointer<vtkDataSet>(vtkUnstructuredGrid*)>& leaf = {}) {
    auto append = vtkSmartPointer<vtkAppendFilter>::New();
    vtkSmartPointer<vtkCompositeDataIterator> it;
    it.TakeReference(vtkMultiBlockDataSet::SafeDownCast(output)->NewIterator());
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(it->GetCurrentDataObject()))
            append->AddInputData(leaf ? leaf(grid) : vtkSmartPointer<vtkDataSet>(grid));
    append->Update();
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->ShallowCopy(append->GetOutput());
    return grid;
}

inline std::vector<glm::vec4> oracle_of(vtkUnstructuredGrid* grid, const FrameSettings& s, const Field& field) {
    return oracle_image(grid, field.array, s, default_transfer_function(field.range[0], field.range[1]));
}

// Within mean 1/255 and 99th percentile 4/255 of the oracle, with `covered` of the frame seen.
inline void expect_near_oracle(const std::vector<glm::vec4>& truth, const std::vector<glm::vec4>& image, const FrameSettings& s,
                               const std::string& what, double covered = 0.05) {
    ASSERT_FALSE(image.empty()) << "no raw image of the frame's size";
    Difference d = compare(truth, image);
    EXPECT_GT(d.covered, covered) << "the view should see " << what;
    EXPECT_LE(d.mean, 1.0 / 255) << what << " against the VTK oracle: " << describe(d, truth, image, s.width);
    EXPECT_LE(d.p99, 4.0 / 255) << what << " against the VTK oracle: " << describe(d, truth, image, s.width);
    if (std::getenv("SHELLMARCH_TEST_FIGURES"))
        std::printf("%s against the VTK oracle: %s\n", what.c_str(), describe(d, truth, image, s.width).c_str());
}

// The same render at 1 rank and at 3 under mpirun, args(raw) writing to the raw image raw: within
// 1/255 of each other.
inline void expect_three_ranks_equal_one(const std::function<std::vector<std::string>(const std::string& raw)>& args,
                                         const FrameSettings& s) {
    TempDir dir;
    ASSERT_TRUE(exits_with(run(args(dir / "one.raw")), 0));
    RunResult many = run_mpi(3, args(dir / "three.raw"));
    ASSERT_TRUE(exits_with(many, 0));
    std::vector<glm::vec4> a = read_raw(dir / "one.raw", s), b = read_raw(dir / "three.raw", s);
    ASSERT_FALSE(a.empty() || b.empty());
    Difference d = compare(a, b);
    EXPECT_GT(d.covered, 0.05);
    EXPECT_LE(d.max, 1.0 / 255) << "1 rank vs 3: " << describe(d, a, b, s.width) << many.describe();
}

}  // namespace reader_checks
