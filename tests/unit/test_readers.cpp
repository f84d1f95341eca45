// Readers on files written at test time: .vtm blocks, voxels, cell data, mixed dimensions; and
// loading part of a dataset, as one rank does.
#include "renderer/mesh/cells.h"
#include "renderer/mesh/progress.h"
#include "renderer/mesh/vtk_io.h"
#include "renderer/mesh/topology.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLMultiBlockDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

using namespace sm;
namespace fs = std::filesystem;

namespace {

std::string temp_dir() {
    char pattern[] = "/tmp/shellmarch-readers-XXXXXX";
    const char* dir = mkdtemp(pattern);
    if (!dir) throw std::runtime_error("mkdtemp failed");
    return dir;
}

// Two unit cubes side by side along x, as the given cell type (voxel or hexahedron).
vtkSmartPointer<vtkUnstructuredGrid> two_cubes(int type, double x0 = 0.0) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i) points->InsertNextPoint(x0 + i, j, k);
    grid->SetPoints(points);
    auto id = [](int i, int j, int k) { return vtkIdType(i + 3 * (j + 2 * k)); };
    for (int i = 0; i < 2; ++i) {
        if (type == VTK_VOXEL) {
            // Voxel order: x fastest, then y, then z.
            vtkIdType v[8] = {id(i, 0, 0), id(i + 1, 0, 0), id(i, 1, 0), id(i + 1, 1, 0),
                              id(i, 0, 1), id(i + 1, 0, 1), id(i, 1, 1), id(i + 1, 1, 1)};
            grid->InsertNextCell(VTK_VOXEL, 8, v);
        } else {
            vtkIdType v[8] = {id(i, 0, 0), id(i + 1, 0, 0), id(i + 1, 1, 0), id(i, 1, 0),
                              id(i, 0, 1), id(i + 1, 0, 1), id(i + 1, 1, 1), id(i, 1, 1)};
            grid->InsertNextCell(VTK_HEXAHEDRON, 8, v);
        }
    }
    return grid;
}

void write_vtu(vtkUnstructuredGrid* grid, const std::string& path) {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetFileName(path.c_str());
    writer->SetInputData(grid);
    ASSERT_EQ(writer->Write(), 1) << path;
}

}  // namespace

TEST(Readers, VoxelsBecomePositiveHexahedra) {
    std::string path = temp_dir() + "/voxels.vtu";
    write_vtu(two_cubes(VTK_VOXEL), path);
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    ASSERT_EQ(ds.clusters.size(), 1u);
    const Cluster& c = ds.clusters[0];
    ASSERT_EQ(c.cell_count(SM_HEX), 2u) << path;
    for (uint e = 0; e < 2; ++e) EXPECT_NEAR(signed_volume(SM_HEX, &c.cells[SM_HEX][8 * e], c.points), 1.0, 1e-6) << "voxel " << e;
    EXPECT_EQ(build_topology(ds.clusters[0]).rewound[SM_HEX], 0u) << "voxels come out wound as VTK's hexahedra";
    fs::remove_all(fs::path(path).parent_path());
}

TEST(Readers, VtmBlocksBecomeClustersAndSurfacesAreSkipped) {
    std::string dir = temp_dir();
    auto tree = vtkSmartPointer<vtkMultiBlockDataSet>::New();
    tree->SetNumberOfBlocks(3);
    tree->SetBlock(0, two_cubes(VTK_HEXAHEDRON));
    tree->SetBlock(1, vtkSmartPointer<vtkPolyData>::New());
    tree->SetBlock(2, two_cubes(VTK_HEXAHEDRON, 2.0));
    auto writer = vtkSmartPointer<vtkXMLMultiBlockDataWriter>::New();
    std::string path = dir + "/blocks.vtm";
    writer->SetFileName(path.c_str());
    writer->SetInputData(tree);
    ASSERT_EQ(writer->Write(), 1);
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    ASSERT_EQ(ds.clusters.size(), 2u) << path;
    EXPECT_EQ(ds.piece_count, 2u);
    for (const Cluster& c : ds.clusters) {
        EXPECT_EQ(c.cell_count(SM_HEX), 2u) << c.name;
        EXPECT_EQ(c.points.size(), 12u) << c.name;
    }
    // The second cluster is the block shifted by two along x.
    EXPECT_FLOAT_EQ(ds.clusters[1].points[0].x - ds.clusters[0].points[0].x, 2.0f);
    fs::remove_all(dir);
}

TEST(Readers, CellDataIsOfferedAsPointDataAveragedOverCells) {
    std::string path = temp_dir() + "/cells.vtu";
    auto grid = two_cubes(VTK_HEXAHEDRON);
    auto values = vtkSmartPointer<vtkDoubleArray>::New();
    values->SetName("heat");
    values->InsertNextValue(1.0);
    values->InsertNextValue(3.0);
    grid->GetCellData()->AddArray(values);
    auto velocity = vtkSmartPointer<vtkDoubleArray>::New();
    velocity->SetName("U");
    velocity->SetNumberOfComponents(3);
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) velocity->InsertNextTuple3(3.0 * double(i), 4.0 * double(i), 0.0);
    grid->GetPointData()->AddArray(velocity);
    write_vtu(grid, path);
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    ASSERT_EQ(ds.fields.size(), 2u);
    const Field& u = ds.fields[0];
    EXPECT_EQ(u.name, "U");
    EXPECT_EQ(u.components, 3);
    EXPECT_DOUBLE_EQ(u.range[0], 0.0);
    EXPECT_DOUBLE_EQ(u.range[1], 5.0 * 11.0);  // |(3i, 4i, 0)| at the last point
    const Field& heat = ds.fields[1];
    EXPECT_EQ(heat.name, "heat");
    EXPECT_EQ(heat.source, FieldSource::Cell);
    // Points of one cell only keep its value, shared points get the mean: 1, 2 and 3.
    EXPECT_DOUBLE_EQ(heat.range[0], 1.0);
    EXPECT_DOUBLE_EQ(heat.range[1], 3.0);
    fs::remove_all(fs::path(path).parent_path());
}

TEST(Readers, SurfaceCellsAreSkippedAndCounted) {
    std::string path = temp_dir() + "/mixed.vtu";
    auto grid = two_cubes(VTK_HEXAHEDRON);
    vtkIdType tri[3] = {0, 1, 3}, line[2] = {0, 1};
    grid->InsertNextCell(VTK_TRIANGLE, 3, tri);
    grid->InsertNextCell(VTK_LINE, 2, line);
    write_vtu(grid, path);
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    EXPECT_EQ(ds.report.skipped_cells, 2u);
    EXPECT_EQ(ds.clusters[0].cell_count(), 2u);
    fs::remove_all(fs::path(path).parent_path());
}

TEST(Readers, MirroredMeshIsRewoundAsAWhole) {
    std::string path = temp_dir() + "/mirrored.vtu";
    auto grid = two_cubes(VTK_HEXAHEDRON);
    auto mirrored = vtkSmartPointer<vtkUnstructuredGrid>::New();
    mirrored->SetPoints(grid->GetPoints());
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
        vtkIdType n;
        const vtkIdType* v;
        grid->GetCellPoints(c, n, v);
        vtkIdType m[8] = {v[4], v[5], v[6], v[7], v[0], v[1], v[2], v[3]};  // top and bottom swapped
        mirrored->InsertNextCell(VTK_HEXAHEDRON, 8, m);
    }
    write_vtu(mirrored, path);
    Progress quiet(false);
    Dataset ds = load_dataset(path, {}, quiet);
    Cluster& c = ds.clusters[0];
    ClusterTopology topo = build_topology(c);
    for (uint e = 0; e < 2; ++e) EXPECT_GT(signed_volume(SM_HEX, &c.cells[SM_HEX][8 * e], c.points), 0.0) << "hex " << e;
    EXPECT_EQ(topo.rewound[SM_HEX], 2u);
    EXPECT_EQ(topo.inverted_cells, 0u);
    fs::remove_all(fs::path(path).parent_path());
}

// What a rank loads of a survey's clusters is exactly those clusters of the whole load, with the
// field range of its own pieces only; pieces it does not own are not read.
TEST(PartialLoad, KeepsExactlyTheSurveyedClustersItIsGiven) {
    const std::string shared = SHELLMARCH_SHARED_DATA;
    struct Input {
        std::string path;
        LoadOptions options;
    };
    LoadOptions metis;
    metis.partition = 3;
    for (const Input& in : {Input{shared + "/flange/partitioned/flange_p4.pvd", {}}, Input{shared + "/bluntfin_tet.vtu", metis}}) {
        SCOPED_TRACE(in.path);
        Progress quiet(false);
        LoadOptions options = in.options;
        options.values_timestep = 0;
        Dataset whole = load_dataset(in.path, options, quiet);
        ClusterSurvey survey = survey_clusters(in.path, options, quiet);
        ASSERT_EQ(survey.cells.size(), whole.clusters.size());
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (size_t c = 0; c < whole.clusters.size(); ++c) {
            EXPECT_EQ(survey.cells[c], whole.clusters[c].cell_count()) << "cluster " << c;
            EXPECT_EQ(survey.piece[c], whole.clusters[c].piece) << "cluster " << c;
            for (const glm::vec3& p : whole.clusters[c].points) {
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
        }
        EXPECT_EQ(survey.lo, lo);
        EXPECT_EQ(survey.hi, hi);
        EXPECT_EQ(survey.values_field, whole.values_field);
        EXPECT_EQ(survey.origin, whole.origin) << "every rank's points are relative to the same origin";

        // Every other cluster, as one rank of two would hold them.
        options.origin = survey.origin;
        options.cluster_pieces = survey.piece;
        options.keep.assign(survey.piece.size(), false);
        for (size_t c = 1; c < options.keep.size(); c += 2) options.keep[c] = true;
        Dataset part = load_dataset(in.path, options, quiet);
        ASSERT_EQ(part.clusters.size(), whole.clusters.size() / 2);
        for (size_t k = 0; k < part.clusters.size(); ++k) {
            const Cluster &a = part.clusters[k], &b = whole.clusters[2 * k + 1];
            EXPECT_EQ(a.cells, b.cells) << "cluster " << 2 * k + 1;
            EXPECT_EQ(a.points, b.points) << "cluster " << 2 * k + 1;
            EXPECT_EQ(part.values[k], whole.values[2 * k + 1]) << "cluster " << 2 * k + 1;
        }
        EXPECT_GE(part.fields[0].range[0], whole.fields[0].range[0]);
        EXPECT_LE(part.fields[0].range[1], whole.fields[0].range[1]);
    }
}

TEST(PartialLoad, PiecesNotWantedAreNotRead) {
    const std::string pvtu = std::string(SHELLMARCH_SHARED_DATA) + "/flange/partitioned/flange_000.pvtu";
    Progress quiet(false);
    Series series = open_series(pvtu);
    std::vector<Piece> pieces = read_step(series, 0, quiet, {false, true, false, true});
    ASSERT_EQ(pieces.size(), 4u);
    for (size_t i = 0; i < pieces.size(); ++i) {
        EXPECT_EQ(pieces[i].grid != nullptr, i % 2 == 1) << pieces[i].name;
        EXPECT_NE(pieces[i].name.find("piece " + std::to_string(i)), std::string::npos) << pieces[i].name;
    }
    std::vector<size_t> visited;
    visit_step(series, 0, quiet, {}, [&](size_t i, Piece& p) {
        EXPECT_TRUE(p.grid) << p.name;
        visited.push_back(i);
    });
    EXPECT_EQ(visited, (std::vector<size_t>{0, 1, 2, 3}));
}

TEST(PartialLoad, SerializedClustersComeBackTheSame) {
    Progress quiet(false);
    LoadOptions options;
    options.partition = 3;
    options.values_timestep = 0;
    Dataset ds = load_dataset(std::string(SHELLMARCH_SHARED_DATA) + "/bluntfin_tet.vtu", options, quiet);
    for (size_t k = 0; k < ds.clusters.size(); ++k) {
        std::vector<uint8_t> bytes = serialize_cluster(ds.clusters[k], ds.values[k]);
        Cluster c;
        std::vector<double> values;
        deserialize_cluster(bytes, c, values);
        EXPECT_EQ(c.name, ds.clusters[k].name);
        EXPECT_EQ(c.piece, ds.clusters[k].piece);
        EXPECT_EQ(c.points, ds.clusters[k].points);
        EXPECT_EQ(c.cells, ds.clusters[k].cells);
        EXPECT_EQ(c.piece_points, ds.clusters[k].piece_points);
        EXPECT_EQ(values, ds.values[k]);
        for (size_t cut : {size_t(0), size_t(5), bytes.size() / 2, bytes.size() - 1}) {
            std::vector<uint8_t> short_bytes(bytes.begin(), bytes.begin() + ptrdiff_t(cut));
            EXPECT_THROW(deserialize_cluster(short_bytes, c, values), std::runtime_error) << "cut at " << cut;
        }
    }
}
