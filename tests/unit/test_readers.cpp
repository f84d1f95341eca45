// Readers on files written at test time: .vtm blocks, voxels, cell data, mixed dimensions.
#include "renderer/mesh/cells.h"
#include "renderer/mesh/progress.h"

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
    EXPECT_EQ(ds.report.inverted_cells, 0u);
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

TEST(Readers, MirroredMeshIsRelabelledAsAWhole) {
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
    const Cluster& c = ds.clusters[0];
    for (uint e = 0; e < 2; ++e) EXPECT_GT(signed_volume(SM_HEX, &c.cells[SM_HEX][8 * e], c.points), 0.0) << "hex " << e;
    EXPECT_EQ(ds.report.inverted_cells, 0u);
    fs::remove_all(fs::path(path).parent_path());
}
