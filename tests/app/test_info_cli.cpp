// `shellmarch info` driven as a subprocess: its counts against VTK's own readers, its shell against
// an independent face count, clusters from --partition and --cluster-array, and the way it fails
// on bad input (exit 1, a message naming the file and the problem, no signal, no hang).

#include "tests/app/run_binary.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCompositeDataIterator.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkExodusIIReader.h>
#include <vtkFloatArray.h>
#include <vtkInformation.h>
#include <vtkIntArray.h>
#include <vtkLogger.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkXMLMultiBlockDataWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <tuple>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <signal.h>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;
using Grid = vtkSmartPointer<vtkUnstructuredGrid>;

namespace {

using namespace app_test;

const fs::path shared = SHELLMARCH_SHARED_DATA;

// The shared .vtu files name an information key of a VTK module we do not link; VTK warns about
// it on every read. Errors still show.
const bool quiet_vtk = [] {
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_ERROR);
    return true;
}();

::testing::AssertionResult exits_nonzero(const RunResult& r) {
    if (r.exited && r.code != 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "expected a non-zero exit status (and no signal)" << r.describe();
}


// stderr holds every one of these (case-insensitive).
::testing::AssertionResult err_has_all(const RunResult& r, std::initializer_list<std::string> needles) {
    std::string text = lower(r.err);
    for (const std::string& n : needles)
        if (text.find(lower(n)) == std::string::npos)
            return ::testing::AssertionFailure() << "stderr lacks '" << n << "'" << r.describe();
    return ::testing::AssertionSuccess();
}

// stderr holds at least one of these (case-insensitive).
::testing::AssertionResult err_has_any(const RunResult& r, std::initializer_list<std::string> needles) {
    std::string text = lower(r.err);
    std::string list;
    for (const std::string& n : needles) {
        if (text.find(lower(n)) != std::string::npos) return ::testing::AssertionSuccess();
        list += (list.empty() ? "'" : ", '") + n + "'";
    }
    return ::testing::AssertionFailure() << "stderr has none of " << list << r.describe();
}


// Runs `info ARGS... --json -q`, expects exit 0 and one JSON object on stdout.
bool info_json(const std::vector<std::string>& args, json& j, RunResult* run_out = nullptr, int timeout_s = 120) {
    std::vector<std::string> a{"info"};
    a.insert(a.end(), args.begin(), args.end());
    a.push_back("--json");
    a.push_back("-q");
    RunResult r = run(a, timeout_s);
    if (run_out) *run_out = r;
    EXPECT_TRUE(exits_with(r, 0));
    if (!(r.exited && r.code == 0)) return false;
    try {
        j = json::parse(r.out);
    } catch (const std::exception& e) {
        ADD_FAILURE() << "stdout is not JSON (" << e.what() << ")" << r.describe() << "\n  stdout:\n" << r.out;
        return false;
    }
    if (!j.is_object()) {
        ADD_FAILURE() << "stdout is not a JSON object" << r.describe() << "\n  stdout:\n" << r.out;
        return false;
    }
    return true;
}

// ---------------------------------------------------------------------------------------------
// Test inputs

void write_vtu(vtkUnstructuredGrid* grid, const std::string& path) {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetInputData(grid);
    writer->SetFileName(path.c_str());
    writer->SetDataModeToAscii();
    if (writer->Write() != 1) throw std::runtime_error("could not write " + path);
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("could not write " + path);
}

void write_first_half(const fs::path& from, const std::string& to) {
    std::string bytes = slurp(from.string());
    ASSERT_GT(bytes.size(), 2u) << from;
    write_text(to, bytes.substr(0, bytes.size() / 2));
}

// Binary: VTK's ASCII reader cannot read back the "nan" and "inf" its writer writes.
bool write_vtu_binary(vtkUnstructuredGrid* grid, const std::string& path) {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetFileName(path.c_str());
    writer->SetInputData(grid);
    writer->SetDataModeToBinary();
    return writer->Write() == 1;
}

Grid grid_with_points(const std::vector<std::array<double, 3>>& pts) {
    auto g = Grid::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    for (const auto& p : pts) points->InsertNextPoint(p.data());
    g->SetPoints(points);
    g->Allocate(16);
    return g;
}

// Two tetrahedra sharing a face (5 points) or one (4 points).
Grid tets(int count) {
    Grid g = grid_with_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}});
    vtkIdType a[4] = {0, 1, 2, 3}, b[4] = {1, 2, 3, 4};
    g->InsertNextCell(VTK_TETRA, 4, a);
    if (count > 1) g->InsertNextCell(VTK_TETRA, 4, b);
    if (count == 1) {
        // Drop the unused fifth point.
        auto points = vtkSmartPointer<vtkPoints>::New();
        for (int i = 0; i < 4; ++i) points->InsertNextPoint(g->GetPoint(i));
        g->SetPoints(points);
    }
    return g;
}

// nx*ny*nz hexahedra on a unit lattice, x index fastest, with the cell array "part" = x / 2.
Grid hex_block(int nx, int ny, int nz) {
    std::vector<std::array<double, 3>> pts;
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i) pts.push_back({double(i), double(j), double(k)});
    Grid g = grid_with_points(pts);
    auto id = [&](int i, int j, int k) { return vtkIdType((k * (ny + 1) + j) * (nx + 1) + i); };
    auto part = vtkSmartPointer<vtkIntArray>::New();
    part->SetName("part");
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                vtkIdType v[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                                  id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
                g->InsertNextCell(VTK_HEXAHEDRON, 8, v);
                part->InsertNextValue(i / 2);
            }
    g->GetCellData()->AddArray(part);
    return g;
}

std::string pvd(const std::vector<std::pair<double, std::string>>& steps) {
    std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& [t, file] : steps) {
        char line[512];
        std::snprintf(line, sizeof line, "    <DataSet timestep=\"%g\" part=\"0\" file=\"%s\"/>\n", t, file.c_str());
        s += line;
    }
    return s + "  </Collection>\n</VTKFile>\n";
}

// ---------------------------------------------------------------------------------------------
// The oracle: the file read with VTK's own readers

const char* const type_keys[4] = {"tetra", "pyramid", "wedge", "hexahedron"};

// Index into type_keys of a 3-D cell type shellmarch renders, -1 otherwise.
int type_slot(int vtk_type) {
    switch (vtk_type) {
        case VTK_TETRA: return 0;
        case VTK_PYRAMID: return 1;
        case VTK_WEDGE: return 2;
        case VTK_VOXEL:
        case VTK_HEXAHEDRON: return 3;
        default: return -1;
    }
}

struct PieceCount {
    std::array<uint64_t, 4> cells{};
    uint64_t points = 0;  // distinct point ids that the 3-D cells use
    uint64_t other = 0;   // every other cell
};

PieceCount count_piece(vtkUnstructuredGrid* g) {
    PieceCount c;
    std::vector<char> used(size_t(g->GetNumberOfPoints()), 0);
    for (vtkIdType i = 0; i < g->GetNumberOfCells(); ++i) {
        int slot = type_slot(g->GetCellType(i));
        if (slot < 0) {
            ++c.other;
            continue;
        }
        ++c.cells[size_t(slot)];
        vtkIdType n;
        const vtkIdType* ids;
        g->GetCellPoints(i, n, ids);
        for (vtkIdType k = 0; k < n; ++k)
            if (ids[k] >= 0 && size_t(ids[k]) < used.size()) used[size_t(ids[k])] = 1;
    }
    for (char u : used) c.points += uint64_t(u);
    return c;
}

std::string extension(const std::string& path) { return lower(fs::path(path).extension().string()); }

bool is_exodus(const std::string& path) {
    std::string e = extension(path);
    return e == ".e" || e == ".ex2" || e == ".exo" || e == ".g";
}

// A .pvd's datasets grouped by timestep, in increasing time; paths resolved against its folder.
std::map<double, std::vector<std::string>> pvd_steps(const std::string& path) {
    std::string text = slurp(path);
    std::map<double, std::vector<std::string>> steps;
    std::regex dataset("<DataSet\\b[^>]*>"), timestep("timestep\\s*=\\s*\"([^\"]*)\""), file("file\\s*=\\s*\"([^\"]*)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), dataset); it != std::sregex_iterator(); ++it) {
        std::string element = it->str();
        std::smatch t, f;
        double time = 0.0;
        if (std::regex_search(element, t, timestep)) time = std::stod(t[1].str());
        if (std::regex_search(element, f, file)) steps[time].push_back((fs::path(path).parent_path() / f[1].str()).string());
    }
    return steps;
}

// A copy that owns its arrays: a reader that runs again (the next piece) must not change it.
Grid keep(vtkUnstructuredGrid* output) {
    auto g = Grid::New();
    g->DeepCopy(output);
    return g;
}

std::vector<double> vtk_times(const std::string& path) {
    std::string e = extension(path);
    if (e == ".pvd") {
        std::vector<double> times;
        for (const auto& [t, files] : pvd_steps(path)) times.push_back(t);
        return times;
    }
    if (is_exodus(path)) {
        auto reader = vtkSmartPointer<vtkExodusIIReader>::New();
        reader->SetFileName(path.c_str());
        reader->UpdateInformation();
        vtkInformation* info = reader->GetOutputInformation(0);
        std::vector<double> times;
        if (info->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS())) {
            const double* t = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
            times.assign(t, t + info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
        }
        if (times.empty()) times.push_back(0.0);
        return times;
    }
    return {0.0};
}

// Every piece (pvtu piece, Exodus element block, pvd part) of one timestep.
std::vector<Grid> vtk_read(const std::string& path, size_t step = 0) {
    std::string e = extension(path);
    std::vector<Grid> pieces;
    if (e == ".vtu") {
        auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
        reader->SetFileName(path.c_str());
        reader->Update();
        pieces.push_back(keep(reader->GetOutput()));
    } else if (e == ".vtk") {
        auto reader = vtkSmartPointer<vtkUnstructuredGridReader>::New();
        reader->SetFileName(path.c_str());
        reader->Update();
        pieces.push_back(keep(reader->GetOutput()));
    } else if (e == ".pvtu") {
        auto reader = vtkSmartPointer<vtkXMLPUnstructuredGridReader>::New();
        reader->SetFileName(path.c_str());
        reader->UpdateInformation();
        int n = reader->GetNumberOfPieces();
        for (int i = 0; i < n; ++i) {
            reader->UpdatePiece(i, n, 0);
            pieces.push_back(keep(reader->GetOutput()));
        }
    } else if (e == ".pvd") {
        auto steps = pvd_steps(path);
        auto it = steps.begin();
        std::advance(it, std::min(step, steps.size()));
        if (it != steps.end())
            for (const std::string& file : it->second) {
                std::vector<Grid> more = vtk_read(file, 0);
                pieces.insert(pieces.end(), more.begin(), more.end());
            }
    } else if (is_exodus(path)) {
        auto reader = vtkSmartPointer<vtkExodusIIReader>::New();
        reader->SetFileName(path.c_str());
        reader->UpdateInformation();
        for (int i = 0; i < reader->GetNumberOfObjects(vtkExodusIIReader::ELEM_BLOCK); ++i)
            reader->SetObjectStatus(vtkExodusIIReader::ELEM_BLOCK, i, 1);
        reader->SetAllArrayStatus(vtkExodusIIReader::NODAL, 1);
        reader->SetAllArrayStatus(vtkExodusIIReader::ELEM_BLOCK, 1);
        // Id arrays are the reader's bookkeeping, not the file's fields.
        reader->GenerateObjectIdCellArrayOff();
        reader->GenerateGlobalElementIdArrayOff();
        reader->GenerateGlobalNodeIdArrayOff();
        reader->SetTimeStep(int(step));
        reader->Update();
        auto* tree = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
        if (tree) {
            vtkSmartPointer<vtkCompositeDataIterator> iter;
            iter.TakeReference(tree->NewIterator());
            for (iter->InitTraversal(); !iter->IsDoneWithTraversal(); iter->GoToNextItem())
                if (auto* g = vtkUnstructuredGrid::SafeDownCast(iter->GetCurrentDataObject())) pieces.push_back(keep(g));
        }
    }
    return pieces;
}

// ---------------------------------------------------------------------------------------------
// 1. Counts, timesteps and field ranges against VTK, for every shared dataset

const std::vector<std::string> shared_files = {
    "bluntfin_hex.vtu", "bluntfin_tet.vtu", "disk_out_ref.ex2", "motorBike_100.vtu", "mug.e",
    "spx.vtk",          "flange/flange.pvd", "flange/partitioned/flange_p4.pvd",
};

class SharedDataset : public ::testing::TestWithParam<std::string> {
protected:
    std::string path() const { return (shared / GetParam()).string(); }
};

std::string param_name(const ::testing::TestParamInfo<std::string>& info) {
    std::string name = fs::path(info.param).filename().string();
    for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return name;
}

TEST_P(SharedDataset, CountsMatchVtkReaders) {
    const std::string file = path();
    ASSERT_TRUE(fs::exists(file)) << "shared dataset missing: " << file;
    std::vector<Grid> pieces = vtk_read(file);
    ASSERT_FALSE(pieces.empty()) << "VTK read no unstructured grid from " << file;
    std::vector<double> times = vtk_times(file);

    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    const std::string where = "\n  file: " + file + r.describe();

    ASSERT_TRUE(j.contains("clusters") && j["clusters"].is_array()) << where;
    EXPECT_EQ(j.value("pieces", -1), int(pieces.size())) << "pieces: shellmarch vs VTK" << where;
    ASSERT_EQ(j["clusters"].size(), pieces.size()) << "one cluster per piece/block: shellmarch vs VTK" << where;

    std::array<uint64_t, 4> total{};
    uint64_t total_points = 0, total_other = 0;
    for (size_t p = 0; p < pieces.size(); ++p) {
        PieceCount c = count_piece(pieces[p]);
        const json& cl = j["clusters"][p];
        for (size_t t = 0; t < 4; ++t) {
            EXPECT_EQ(cl["cells"].value(type_keys[t], uint64_t(0) - 1), c.cells[t])
                << "cluster " << p << " (" << cl.value("name", "?") << ") " << type_keys[t] << " cells: shellmarch vs VTK" << where;
            total[t] += c.cells[t];
        }
        EXPECT_EQ(cl.value("points", uint64_t(0) - 1), c.points)
            << "cluster " << p << " (" << cl.value("name", "?") << ") points used by 3-D cells: shellmarch vs VTK" << where;
        total_points += c.points;
        total_other += c.other;
    }
    uint64_t cell_count = 0;
    for (size_t t = 0; t < 4; ++t) {
        EXPECT_EQ(j["cells"].value(type_keys[t], uint64_t(0) - 1), total[t])
            << "total " << type_keys[t] << " cells: shellmarch vs VTK" << where;
        cell_count += total[t];
    }
    EXPECT_EQ(j.value("cell_count", uint64_t(0) - 1), cell_count) << "cell_count: shellmarch vs VTK" << where;
    EXPECT_EQ(j.value("points", uint64_t(0) - 1), total_points) << "points summed over clusters: shellmarch vs VTK" << where;
    EXPECT_EQ(j.value("skipped_cells", uint64_t(0) - 1), total_other) << "skipped (non-3-D) cells: shellmarch vs VTK" << where;

    // The bounds of the points that 3-D cells use, as VTK reads them.
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const Grid& g : pieces)
        for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) {
            if (type_slot(g->GetCellType(c)) < 0) continue;
            vtkIdType n;
            const vtkIdType* ids;
            g->GetCellPoints(c, n, ids);
            for (vtkIdType k = 0; k < n; ++k) {
                double x[3];
                g->GetPoint(ids[k], x);
                for (int a = 0; a < 3; ++a) {
                    lo[a] = std::min(lo[a], x[a]);
                    hi[a] = std::max(hi[a], x[a]);
                }
            }
        }
    ASSERT_TRUE(j.contains("bounds") && j["bounds"].size() == 6) << where;
    for (int a = 0; a < 3; ++a) {
        const double scale = 1e-6 * std::max(1.0, hi[a] - lo[a]);
        EXPECT_NEAR(j["bounds"][2 * a].get<double>(), lo[a], scale) << "bounds, axis " << a << " min: shellmarch vs VTK" << where;
        EXPECT_NEAR(j["bounds"][2 * a + 1].get<double>(), hi[a], scale) << "bounds, axis " << a << " max: shellmarch vs VTK" << where;
    }

    EXPECT_EQ(j.value("timesteps", size_t(0)), times.size()) << "timesteps: shellmarch vs VTK" << where;
    ASSERT_TRUE(j.contains("times") && j["times"].is_array()) << where;
    ASSERT_EQ(j["times"].size(), times.size()) << where;
    for (size_t s = 0; s < times.size(); ++s)
        EXPECT_NEAR(j["times"][s].get<double>(), times[s], 1e-9 * std::max(1.0, std::abs(times[s])))
            << "time of step " << s << ": shellmarch vs VTK" << where;
}

TEST_P(SharedDataset, PointFieldRangesMatchVtkOverEveryTimestep) {
    const std::string file = path();
    ASSERT_TRUE(fs::exists(file)) << "shared dataset missing: " << file;
    std::vector<double> times = vtk_times(file);

    // name -> {components, lo, hi} over every piece of every timestep.
    struct Range {
        int components;
        double lo, hi;
    };
    std::map<std::string, Range> ranges;
    std::vector<Grid> first;
    for (size_t s = 0; s < times.size(); ++s) {
        std::vector<Grid> pieces = vtk_read(file, s);
        ASSERT_FALSE(pieces.empty()) << "VTK read nothing from " << file << " timestep " << s;
        if (s == 0) {
            first = pieces;
            vtkPointData* pd = pieces[0]->GetPointData();
            for (int a = 0; a < pd->GetNumberOfArrays(); ++a) {
                vtkDataArray* array = pd->GetArray(a);
                if (!array || !array->GetName() || std::string(array->GetName()).rfind("vtk", 0) == 0) continue;
                bool everywhere = true;
                for (const Grid& g : pieces) {
                    vtkDataArray* other = g->GetPointData()->GetArray(array->GetName());
                    everywhere = everywhere && other && other->GetNumberOfComponents() == array->GetNumberOfComponents();
                }
                if (everywhere)
                    ranges[array->GetName()] = {array->GetNumberOfComponents(), std::numeric_limits<double>::infinity(),
                                                -std::numeric_limits<double>::infinity()};
            }
        }
        for (auto& [name, range] : ranges) {
            for (const Grid& g : pieces) {
                vtkDataArray* array = g->GetPointData()->GetArray(name.c_str());
                ASSERT_NE(array, nullptr) << file << " timestep " << s << " lacks point array " << name;
                if (array->GetNumberOfTuples() == 0) continue;
                double lh[2];
                array->GetRange(lh, range.components > 1 ? -1 : 0);  // -1: the vector's magnitude
                range.lo = std::min(range.lo, lh[0]);
                range.hi = std::max(range.hi, lh[1]);
            }
        }
    }
    ASSERT_FALSE(ranges.empty()) << file << " has no point arrays to check";

    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    const std::string where = "\n  file: " + file + r.describe();
    ASSERT_TRUE(j.contains("fields") && j["fields"].is_array()) << where;

    for (const auto& [name, range] : ranges) {
        const json* field = nullptr;
        for (const json& f : j["fields"])
            if (f.value("array", "") == name && f.value("source", "") == "point") field = &f;
        if (!field) {
            ADD_FAILURE() << "point array '" << name << "' is not listed as a point field" << where;
            continue;
        }
        EXPECT_EQ(field->value("name", ""), name) << "field name of point array " << name << where;
        EXPECT_EQ(field->value("components", -1), range.components) << "components of " << name << where;
        EXPECT_EQ(field->value("magnitude", false), range.components > 1) << "magnitude flag of " << name << where;
        ASSERT_TRUE(field->contains("range") && (*field)["range"].is_array() && (*field)["range"].size() == 2 &&
                    (*field)["range"][0].is_number() && (*field)["range"][1].is_number())
            << "range of " << name << " is not [lo, hi]: " << field->dump() << where;
        double lo = (*field)["range"][0].get<double>(), hi = (*field)["range"][1].get<double>();
        double tol = 1e-5 * std::max({std::abs(range.lo), std::abs(range.hi), 1e-30});
        EXPECT_NEAR(lo, range.lo, tol) << "range minimum of " << name << " over " << times.size()
                                       << " timesteps: shellmarch vs VTK" << where;
        EXPECT_NEAR(hi, range.hi, tol) << "range maximum of " << name << " over " << times.size()
                                       << " timesteps: shellmarch vs VTK" << where;
    }
    for (const json& f : j["fields"]) {
        if (f.value("source", "") == "point") {
            EXPECT_TRUE(ranges.count(f.value("array", ""))) << "point field " << f.dump() << " is no point array VTK reads" << where;
        }
    }
}

INSTANTIATE_TEST_SUITE_P(info_cli, SharedDataset, ::testing::ValuesIn(shared_files), param_name);

// ---------------------------------------------------------------------------------------------
// 2. Shell faces against a face count of our own

// Faces (as sorted vertex ids) that appear once, and how many appear three or more times.
template <size_t N>
std::pair<uint64_t, uint64_t> count_boundary(vtkUnstructuredGrid* g, int cell_type, const std::vector<std::array<int, N>>& faces) {
    std::map<std::array<vtkIdType, N>, int> count;
    for (vtkIdType i = 0; i < g->GetNumberOfCells(); ++i) {
        if (g->GetCellType(i) != cell_type) continue;
        vtkIdType n;
        const vtkIdType* ids;
        g->GetCellPoints(i, n, ids);
        for (const auto& f : faces) {
            std::array<vtkIdType, N> key;
            for (size_t k = 0; k < N; ++k) key[k] = ids[f[k]];
            std::sort(key.begin(), key.end());
            ++count[key];
        }
    }
    uint64_t once = 0, more = 0;
    for (const auto& [key, c] : count) {
        once += c == 1;
        more += c > 2;
    }
    return {once, more};
}

TEST(info_cli_Shell, TetrahedraShellIsTheFacesUsedOnce) {
    const std::string file = (shared / "spx.vtk").string();
    std::vector<Grid> pieces = vtk_read(file);
    ASSERT_EQ(pieces.size(), 1u) << file;
    PieceCount c = count_piece(pieces[0]);
    ASSERT_EQ(c.cells[0], uint64_t(pieces[0]->GetNumberOfCells())) << file << " is expected to hold only tetrahedra";
    auto [once, nonmanifold] =
        count_boundary<3>(pieces[0], VTK_TETRA, {{{0, 1, 2}}, {{0, 1, 3}}, {{1, 2, 3}}, {{0, 2, 3}}});
    ASSERT_GT(once, 0u);

    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    EXPECT_EQ(j.value("shell_triangles", uint64_t(0)), once)
        << "shell triangles: shellmarch vs faces used by one tetrahedron" << "\n  file: " << file << r.describe();
    EXPECT_EQ(j.value("nonmanifold_faces", uint64_t(0) - 1), nonmanifold) << "non-manifold faces" << r.describe();
    EXPECT_EQ(j["clusters"][0].value("shell_quad_triangles", uint64_t(0) - 1), 0u) << r.describe();
}

TEST(info_cli_Shell, HexahedraShellIsTwoTrianglesPerQuadUsedOnce) {
    const std::string file = (shared / "bluntfin_hex.vtu").string();
    std::vector<Grid> pieces = vtk_read(file);
    ASSERT_EQ(pieces.size(), 1u) << file;
    PieceCount c = count_piece(pieces[0]);
    ASSERT_EQ(c.cells[3], uint64_t(pieces[0]->GetNumberOfCells())) << file << " is expected to hold only hexahedra";
    // The six faces of a VTK hexahedron.
    auto [once, nonmanifold] = count_boundary<4>(
        pieces[0], VTK_HEXAHEDRON,
        {{{0, 3, 2, 1}}, {{4, 5, 6, 7}}, {{0, 1, 5, 4}}, {{1, 2, 6, 5}}, {{2, 3, 7, 6}}, {{3, 0, 4, 7}}});
    ASSERT_GT(once, 0u);

    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    EXPECT_EQ(j.value("shell_triangles", uint64_t(0)), 2 * once)
        << "shell triangles: shellmarch vs 2 x quads used by one hexahedron (" << once << " quads)" << "\n  file: " << file
        << r.describe();
    EXPECT_EQ(j["clusters"][0].value("shell_quad_triangles", uint64_t(0)), 2 * once) << r.describe();
    EXPECT_EQ(j.value("nonmanifold_faces", uint64_t(0) - 1), nonmanifold) << "non-manifold faces" << r.describe();
}

// ---------------------------------------------------------------------------------------------
// 3. --partition

TEST(info_cli_Partition, EightMetisClustersCoverTheMeshAndAddInterfaceShell) {
    const std::string file = (shared / "bluntfin_tet.vtu").string();
    json whole, parts;
    RunResult rw, rp;
    ASSERT_TRUE(info_json({file}, whole, &rw));
    ASSERT_TRUE(info_json({file, "--partition", "8"}, parts, &rp));
    const std::string where = "\n  file: " + file + rp.describe();

    ASSERT_EQ(parts["clusters"].size(), 8u) << where;
    EXPECT_EQ(parts.value("pieces", 0), 1) << where;
    uint64_t cells = 0, shell = 0;
    for (size_t i = 0; i < parts["clusters"].size(); ++i) {
        const json& c = parts["clusters"][i];
        uint64_t n = 0;
        for (const char* key : type_keys) n += c["cells"].value(key, uint64_t(0));
        EXPECT_GT(n, 0u) << "cluster " << i << " is empty" << where;
        EXPECT_GT(c.value("points", uint64_t(0)), 0u) << "cluster " << i << " has no points" << where;
        cells += n;
        shell += c.value("shell_triangles", uint64_t(0));
    }
    EXPECT_EQ(cells, 187395u) << "cells summed over the 8 clusters" << where;
    EXPECT_EQ(parts.value("cell_count", uint64_t(0)), 187395u) << where;
    EXPECT_EQ(parts.value("shell_triangles", uint64_t(0)), shell) << "total shell vs sum over clusters" << where;
    uint64_t unpartitioned = whole.value("shell_triangles", uint64_t(0));
    EXPECT_GT(shell, unpartitioned) << "interfaces must add shell faces: " << shell << " partitioned vs " << unpartitioned
                                    << " whole" << where;
    if (shell > unpartitioned) {
        EXPECT_EQ((shell - unpartitioned) % 2, 0u) << "each interface face is shell on both sides: " << shell << " - "
                                                   << unpartitioned << " is odd" << where;
    }
    // The points of the clusters cover every point of the whole mesh, interface points more than once.
    EXPECT_GT(parts.value("points", uint64_t(0)), whole.value("points", uint64_t(0))) << where;
}

// ---------------------------------------------------------------------------------------------
// 4. --cluster-array

TEST(info_cli_Points, CellsOnBadPointsAreSkippedAndTheRestRenders) {
    // One NaN point left a black hole, one infinite or 1e38 point blanked the whole image (the
    // bounds overflowed, and dt with them).
    TempDir dir;
    Grid g = hex_block(3, 3, 2);  // 18 hexahedra; point 5 (x = 1, y = 1) is used by four, point 0 by one of them
    g->GetPoints()->SetPoint(0, NAN, 0, 0);
    g->GetPoints()->SetPoint(5, 1e38, 1, 0);
    auto f = vtkSmartPointer<vtkFloatArray>::New();
    f->SetName("f");
    for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) f->InsertNextValue(float(i));
    g->GetPointData()->AddArray(f);
    const std::string file = dir / "holes.vtu";
    ASSERT_TRUE(write_vtu_binary(g, file));
    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    EXPECT_EQ(j.value("cell_count", uint64_t(0)), 14u) << j.dump(2);
    EXPECT_TRUE(err_has_all(r, {"skipped 4 cells that use a point with a NaN, infinite or huge"}));
    RunResult shown = run({"render", file, "--size", "24x24", "--out-raw", dir / "x.raw", "-q"}, 120);
    EXPECT_TRUE(exits_with(shown, 0));
    EXPECT_EQ(shown.err.find("shows nothing"), std::string::npos) << "the other 14 cells should show" << shown.describe();
}

TEST(info_cli_Fields, NonFiniteValuesAreCountedLeftOutOfRangesAndTransparent) {
    // A NaN, +Inf and -Inf made the range [-inf, inf] (null in --json) and the image a solid block.
    TempDir dir;
    const std::string file = dir / "block.vtu";
    Grid g = hex_block(3, 3, 2);
    auto f = vtkSmartPointer<vtkFloatArray>::New(), nan = vtkSmartPointer<vtkFloatArray>::New();
    f->SetName("f");
    nan->SetName("all_nan");
    for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) {
        f->InsertNextValue(i == 0 ? NAN : i == 1 ? INFINITY : i == 2 ? -INFINITY : float(g->GetPoint(i)[0]));
        nan->InsertNextValue(NAN);
    }
    g->GetPointData()->AddArray(f);
    g->GetPointData()->AddArray(nan);
    ASSERT_TRUE(write_vtu_binary(g, file));
    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    bool seen = false;
    for (const json& field : j["fields"]) {
        if (field["name"] != "f") continue;
        seen = true;
        EXPECT_EQ(field["range"], json::array({0.0, 3.0})) << field.dump();
        EXPECT_EQ(field["non_finite"], 3) << field.dump();
    }
    EXPECT_TRUE(seen) << j.dump(2);
    EXPECT_TRUE(err_has_all(r, {"field 'f' has 3 values that are NaN or infinite", "render transparent"}));
    RunResult shown = run({"render", file, "--field", "all_nan", "--size", "16x16", "--out-raw", dir / "x.raw", "-q"}, 120);
    EXPECT_TRUE(exits_with(shown, 0));
    EXPECT_TRUE(err_has_all(shown, {"the frame shows nothing"})) << "an all-NaN field is transparent, not a solid block";
}

TEST(info_cli_ClusterArray, NonFiniteIdsAreRefusedNamingTheCell) {
    // A NaN key breaks std::map's ordering: the whole mesh became one cluster, with exit 0.
    TempDir dir;
    const std::string file = dir / "block.vtu";
    Grid g = hex_block(3, 3, 2);
    auto ids = vtkSmartPointer<vtkFloatArray>::New();
    ids->SetName("fpart");
    for (vtkIdType i = 0; i < g->GetNumberOfCells(); ++i) ids->InsertNextValue(i == 5 ? NAN : float(i % 2));
    g->GetCellData()->AddArray(ids);
    write_vtu(g, file);
    RunResult r = run({"info", file, "--cluster-array", "fpart"}, 60);
    EXPECT_TRUE(rejects(r, "block.vtu"));
    EXPECT_TRUE(err_has_all(r, {"cell 5", "fpart", "finite"}));
}

TEST(info_cli_ClusterArray, OneClusterPerValueOfTheCellArray) {
    TempDir dir;
    const std::string file = dir / "block.vtu";
    write_vtu(hex_block(3, 3, 2), file);  // part = x / 2: 12 cells in part 0, 6 in part 1

    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file, "--cluster-array", "part"}, j, &r));
    const std::string where = "\n  file: " + file + r.describe();
    ASSERT_EQ(j["clusters"].size(), 2u) << where;
    const uint64_t expected_cells[2] = {12, 6}, expected_points[2] = {3 * 4 * 3, 2 * 4 * 3};
    for (size_t i = 0; i < 2; ++i) {
        const json& c = j["clusters"][i];
        EXPECT_EQ(c["cells"].value("hexahedron", uint64_t(0)), expected_cells[i]) << "cluster " << i << " (part " << i << ")" << where;
        EXPECT_EQ(c["cells"].value("tetra", uint64_t(1)), 0u) << where;
        EXPECT_EQ(c.value("points", uint64_t(0)), expected_points[i]) << "points of cluster " << i << where;
        // A box of a x b x c hexahedra has 2(ab + bc + ca) boundary quads.
        uint64_t a = i == 0 ? 2 : 1, quads = 2 * (a * 3 + 3 * 2 + 2 * a);
        EXPECT_EQ(c.value("shell_triangles", uint64_t(0)), 2 * quads) << "shell of cluster " << i << where;
    }
    EXPECT_EQ(j.value("cell_count", uint64_t(0)), 18u) << where;

    RunResult bad = run({"info", file, "--cluster-array", "nope"}, 60);
    EXPECT_TRUE(rejects(bad, "block.vtu"));
    EXPECT_TRUE(err_has_all(bad, {"nope"}));
}

// ---------------------------------------------------------------------------------------------
// 5. Bad inputs: exit 1, the file named, the problem named, in bounded time

constexpr int bad_input_timeout_s = 60;

RunResult info_run(const std::string& file, std::vector<std::string> more = {}) {
    std::vector<std::string> args{"info", file};
    args.insert(args.end(), more.begin(), more.end());
    return run(args, bad_input_timeout_s);
}

TEST(info_cli_BadInput, EmptyFile) {
    TempDir dir;
    const std::string file = dir / "x.vtu";
    write_text(file, "");
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "x.vtu"));
    EXPECT_TRUE(err_has_all(r, {"empty"}));
}

TEST(info_cli_BadInput, TruncatedFiles) {
    TempDir dir;
    for (std::string name : {"bluntfin_tet.vtu", "spx.vtk", "disk_out_ref.ex2"}) {
        SCOPED_TRACE(name);
        const std::string file = dir / ("half_" + name);
        write_first_half(shared / name, file);
        RunResult r = info_run(file);
        EXPECT_TRUE(rejects(r, "half_" + name));
        EXPECT_TRUE(err_has_any(r, {"truncat", "short", "error reading", "cannot read", "unexpected end", "end of file",
                                    "premature", "corrupt"}));
    }
}

// Files cut short near their end, in the last data arrays: the readers say little or nothing, but
// the data is incomplete all the same.
TEST(info_cli_BadInput, FilesMissingTheirLastBytes) {
    TempDir dir;
    const std::pair<std::string, double> cuts[] = {{"spx.vtk", 0.99}, {"disk_out_ref.ex2", 0.75}, {"mug.e", 0.5}};
    for (const auto& [name, fraction] : cuts) {
        SCOPED_TRACE(name + " cut to " + std::to_string(int(fraction * 100)) + "%");
        std::string bytes = slurp((shared / name).string());
        ASSERT_GT(bytes.size(), 100u) << name;
        const std::string file = dir / ("cut_" + name);
        write_text(file, bytes.substr(0, size_t(double(bytes.size()) * fraction)));
        RunResult r = info_run(file);
        EXPECT_TRUE(rejects(r, "cut_" + name));
        EXPECT_TRUE(err_has_any(r, {"truncat", "short", "error reading", "cannot read", "unexpected end", "end of file",
                                    "premature", "corrupt", "incomplete"}));
    }
}

// A word among an ASCII file's point coordinates: VTK's legacy reader read on and crashed
// (SEGV in ReadMeshSimple; tests/fuzz/fuzz_mesh found it in spx.vtk's points).
TEST(info_cli_BadInput, AWordAmongLegacyPointsIsRefusedNotACrash) {
    TempDir dir;
    std::ifstream in(std::string(SHELLMARCH_SHARED_DATA) + "/spx.vtk");
    ASSERT_TRUE(in) << "the shared spx.vtk";
    std::string text, line;
    for (int n = 1; std::getline(in, line); ++n) {
        if (n == 660) line = "     1.31533003     -field918001      2.80019999";  // point 653's y
        text += line + "\n";
    }
    const std::string file = dir / "word.vtk";
    write_text(file, text);
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "word.vtk"));
    EXPECT_TRUE(err_has_all(r, {"POINTS 2896", "'-field918001'", "not a number"}));
}

// An EnSight case file as tests/fuzz/fuzz_mesh broke it: VTK's reader loops for ever on a line no
// section expects, and dereferences null on a variable line it half parses; a second VARIABLE
// section leaks its first. Each is refused naming the line, within the run's time limit.
TEST(info_cli_BadInput, EnSightCaseLinesVtkCannotReadAreNamedNotLoopedOn) {
    const std::string geo = std::string(SHELLMARCH_DATA) + "/../tests/fuzz/ensight_case/mesh.geo";
    const std::string head = "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: mesh.geo\n";
    const std::vector<std::pair<std::string, std::string>> broken = {
        {head + "Vgold\nVARIABLE\nscalar per node: f mesh.f\n", "line 5, 'Vgold'"},
        {head + "VARIABLE\nscalar per no: f mesh.f\n", "line 6, 'scalar per no: f mesh.f'"},
        {head + "VARIABLE\nscalar per node: f mesh.f\nVARIABLE\nscalar per node: g mesh.f\n", "second VARIABLE section"},
        {head + "TIME\ntime set: 1\nnumber of steps: 999999999\ntime values: 0\n", "999999999 time steps"}};
    for (const auto& [text, said] : broken) {
        TempDir dir;
        fs::copy(geo, dir / "mesh.geo");
        write_text(dir / "mesh.case", text);
        RunResult r = run({"info", dir / "mesh.case"}, 30);
        EXPECT_TRUE(rejects(r, "mesh.case")) << text;
        EXPECT_NE(r.err.find(said), std::string::npos) << r.describe();
    }
}

TEST(info_cli_BadInput, NonexistentFile) {
    TempDir dir;
    const std::string file = dir / "not_there.vtu";
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "not_there.vtu"));
    EXPECT_TRUE(err_has_any(r, {"no such file", "not found", "does not exist", "missing"}));
}

// Quadratic and serendipity cells are cut into linear ones (render_cli_Quadratic,
// polyhedra_cli_Serendipity); a Lagrange hexahedron of order 2 (27 nodes), which shellmarch does
// not take, is refused naming the cell and its type.
TEST(info_cli_BadInput, LagrangeHexahedronIsRejectedNamingCellAndType) {
    TempDir dir;
    const std::string file = dir / "lagrange.vtu";
    std::vector<std::array<double, 3>> points;
    for (int k = 0; k < 27; ++k) points.push_back({double(k % 3), double((k / 3) % 3), double(k / 9)});
    Grid g = grid_with_points(points);
    vtkIdType tet[4] = {0, 1, 3, 9}, hex[27];
    for (int k = 0; k < 27; ++k) hex[k] = k;
    g->InsertNextCell(VTK_TETRA, 4, tet);                    // cell 0 is fine
    g->InsertNextCell(VTK_LAGRANGE_HEXAHEDRON, 27, hex);    // cell 1 is not
    write_vtu(g, file);
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "lagrange.vtu"));
    EXPECT_TRUE(err_has_all(r, {"cell 1", "LagrangeHexahedron", "72"}));
    EXPECT_TRUE(err_has_all(r, {"polyhedra", "hexahedra (20, 24 and 27 nodes)"})) << "the message lists what is rendered";
}

// A polyhedron is cut around its centre: a cube's six quads become six pyramids on one derived
// point; with a tetrahedron beside it, 7 cells.
TEST(info_cli_Polyhedra, ACubeIsSixPyramidsAroundItsCentre) {
    TempDir dir;
    const std::string file = dir / "polyhedron.vtu";
    Grid g = grid_with_points({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {0, 0, -1}});
    vtkIdType tet[4] = {0, 1, 3, 8};
    g->InsertNextCell(VTK_TETRA, 4, tet);
    vtkIdType cube[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    vtkIdType faces[] = {4, 0, 3, 2, 1, 4, 4, 5, 6, 7, 4, 0, 1, 5, 4, 4, 1, 2, 6, 5, 4, 2, 3, 7, 6, 4, 3, 0, 4, 7};
    g->InsertNextCell(VTK_POLYHEDRON, 8, cube, 6, faces);
    write_vtu(g, file);
    RunResult r = info_run(file, {"--json"});
    ASSERT_TRUE(exits_with(r, 0));
    json j = json::parse(r.out);
    EXPECT_EQ(j["polyhedra"], 1u) << r.out;
    EXPECT_EQ(j["polyhedron_cells"]["pyramid"], 6u) << r.out;
    EXPECT_EQ(j["polyhedron_cells"]["tetra"], 0u) << r.out;
    EXPECT_EQ(j["derived_points"], 1u) << r.out;
    EXPECT_EQ(j["cell_count"], 7u) << r.out;
    EXPECT_EQ(j["inverted_cells"], 0u) << r.out;
    // The tet's face on the cube's bottom is half of the pyramid's base: two faces that do not
    // match, so the shell is the cube's 12 triangles and the tet's 4.
    EXPECT_EQ(j["shell_triangles"], 16u) << r.out;
    RunResult text = info_run(file);
    ASSERT_TRUE(exits_with(text, 0));
    EXPECT_NE(text.out.find("from 1 polyhedron, cut around its centre into 6 pyramid"), std::string::npos) << text.out;
}

TEST(info_cli_BadInput, OnlySurfaceCellsMeansNoVolumeCells) {
    TempDir dir;
    const std::string file = dir / "triangles.vtu";
    Grid g = grid_with_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
    vtkIdType a[3] = {0, 1, 2}, b[3] = {1, 3, 2};
    g->InsertNextCell(VTK_TRIANGLE, 3, a);
    g->InsertNextCell(VTK_TRIANGLE, 3, b);
    write_vtu(g, file);
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "triangles.vtu"));
    EXPECT_TRUE(err_has_all(r, {"no volume cells", "skipped"}));
}

TEST(info_cli_BadInput, SurfaceCellsBesideVolumeCellsAreSkipped) {
    TempDir dir;
    const std::string file = dir / "mixed.vtu";
    Grid g = tets(2);
    vtkIdType t0[3] = {0, 1, 2}, t1[3] = {0, 1, 3}, t2[3] = {1, 2, 4};
    g->InsertNextCell(VTK_TRIANGLE, 3, t0);
    g->InsertNextCell(VTK_TRIANGLE, 3, t1);
    g->InsertNextCell(VTK_TRIANGLE, 3, t2);
    write_vtu(g, file);
    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    EXPECT_EQ(j.value("skipped_cells", uint64_t(0)), 3u) << r.describe();
    EXPECT_EQ(j["cells"].value("tetra", uint64_t(0)), 2u) << r.describe();
    EXPECT_EQ(j.value("points", uint64_t(0)), 5u) << r.describe();
    EXPECT_EQ(j.value("shell_triangles", uint64_t(0)), 6u) << "two tetrahedra sharing a face" << r.describe();
    // One warning about the skipped cells.
    std::string err = lower(r.err);
    size_t warnings = 0;
    for (size_t at = err.find("skipped"); at != std::string::npos; at = err.find("skipped", at + 1)) ++warnings;
    EXPECT_EQ(warnings, 1u) << "one warning about the skipped cells expected" << r.describe();
}

TEST(info_cli_BadInput, MissingFieldListsTheFields) {
    const std::string file = (shared / "spx.vtk").string();
    RunResult r = info_run(file, {"--field", "nope"});
    EXPECT_TRUE(rejects(r, "spx.vtk"));
    EXPECT_TRUE(err_has_all(r, {"'nope'", "scalars"}));
}

TEST(info_cli_BadInput, TopologyChangingAcrossPvdTimesteps) {
    TempDir dir;
    write_vtu(tets(1), dir / "step0.vtu");
    write_vtu(tets(2), dir / "step1.vtu");
    const std::string file = dir / "changing.pvd";
    write_text(file, pvd({{0.0, "step0.vtu"}, {1.0, "step1.vtu"}}));
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "changing.pvd"));
    EXPECT_TRUE(err_has_all(r, {"timestep 1", "topology"}));
}

TEST(info_cli_BadInput, HeadersClaimingImpossibleCountsAreRefusedBeforeReading) {
    // NumberOfCells="-5" crashed VTK's XML reader; 2e9 cells in a file of a few KB, or CELLS
    // 1000000000 in a 200-byte legacy file, had the readers allocate gigabytes.
    TempDir dir;
    write_vtu(tets(2), dir / "good.vtu");
    const std::string text = slurp(dir / "good.vtu");
    const size_t at = text.find("NumberOfCells=\"") + 15;
    ASSERT_NE(at, std::string::npos + 15);
    for (const std::string claim : {"-5", "2000000000", "2e9", "abc"}) {
        SCOPED_TRACE(claim);
        std::string bad = text;
        bad.replace(at, bad.find('"', at) - at, claim);
        write_text(dir / "bad.vtu", bad);
        RunResult r = info_run(dir / "bad.vtu");
        EXPECT_TRUE(rejects(r, "bad.vtu"));
        EXPECT_TRUE(err_has_all(r, {"NumberOfCells", claim}));
    }
    write_text(dir / "bad.vtk", "# vtk DataFile Version 3.0\nclaims\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
                                "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1000000000 5000000000\n4 0 1 2 3\n");
    RunResult r = info_run(dir / "bad.vtk");
    EXPECT_TRUE(rejects(r, "bad.vtk"));
    EXPECT_TRUE(err_has_all(r, {"CELLS", "5000000000"}));
}

TEST(info_cli_BadInput, HeaderCountsSmallerThanTheDataAreRefused) {
    // VTK reads as many values as the header claims: a smaller NumberOfCells or NumberOfPoints
    // dropped the rest of the mesh without a word. Every encoding VTK writes is held to it.
    TempDir dir;
    Grid grid = hex_block(3, 2, 2);
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetInputData(grid);
    struct Mode {
        const char* name;
        int data_mode;
        bool compressed;
    };
    for (Mode mode : {Mode{"ascii", vtkXMLWriter::Ascii, false}, Mode{"binary", vtkXMLWriter::Binary, true},
                      Mode{"appended", vtkXMLWriter::Appended, false}, Mode{"appended-zlib", vtkXMLWriter::Appended, true}}) {
        SCOPED_TRACE(mode.name);
        const std::string good = dir / (std::string(mode.name) + ".vtu");
        writer->SetFileName(good.c_str());
        writer->SetDataMode(mode.data_mode);
        if (mode.compressed) writer->SetCompressorTypeToZLib(); else writer->SetCompressorTypeToNone();
        ASSERT_EQ(writer->Write(), 1);
        EXPECT_EQ(info_run(good).code, 0) << "the unedited file must load";
        const std::string text = slurp(good);
        for (auto [claim, real, smaller] : {std::tuple{"NumberOfCells", "12", "11"}, std::tuple{"NumberOfPoints", "36", "30"}}) {
            std::string from = std::string(claim) + "=\"" + real + "\"";
            size_t at = text.find(from);
            ASSERT_NE(at, std::string::npos) << from;
            std::string bad = text;
            bad.replace(at, from.size(), std::string(claim) + "=\"" + smaller + "\"");
            write_text(dir / "bad.vtu", bad);
            RunResult r = info_run(dir / "bad.vtu");
            EXPECT_TRUE(rejects(r, "bad.vtu"));
            EXPECT_TRUE(err_has_all(r, {std::string(claim) + "=" + smaller, std::string("holds ") + real}));
        }
    }
}

TEST(info_cli_BadInput, ALegacyCellCountBeyondItsSectionIsRefusedBeforeReading) {
    // Found by tests/fuzz/fuzz_mesh: VTK's legacy reader trusts each cell's point count and wrote
    // past its array (valgrind: an invalid write in vtkDataReader::ReadCellsLegacy).
    TempDir dir;
    auto writer = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
    writer->SetInputData(hex_block(2, 1, 1));
    writer->SetFileVersion(vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_4_2);
    for (bool binary : {false, true}) {
        SCOPED_TRACE(binary ? "binary" : "ascii");
        const std::string good = dir / (binary ? "good_binary.vtk" : "good_ascii.vtk");
        writer->SetFileName(good.c_str());
        if (binary) writer->SetFileTypeToBinary(); else writer->SetFileTypeToASCII();
        ASSERT_EQ(writer->Write(), 1);
        EXPECT_EQ(info_run(good).code, 0) << "the unedited file must load";
        std::string text = slurp(good);
        size_t cells = text.find("\nCELLS 2 18\n");
        ASSERT_NE(cells, std::string::npos);
        size_t second = cells + 12;  // the first cell's count
        if (binary) {
            second += 4 * 9;  // the second cell's count, big-endian
            const char big[4] = {0, 0, 0x0b, 0x08};  // 2824
            text.replace(second, 4, big, 4);
        } else {
            second = text.find('\n', second) + 1;
            text.replace(second, 1, "2824");
        }
        write_text(dir / "bad.vtk", text);
        RunResult r = info_run(dir / "bad.vtk");
        EXPECT_TRUE(rejects(r, "bad.vtk"));
        EXPECT_TRUE(err_has_all(r, {"CELLS 2 18", "cell 1 claims 2824 points"}));
    }
    // The keyword glued to the number before it, as VTK reads it (found by the fuzzer too).
    write_text(dir / "glued.vtk", "# vtk DataFile Version 3.0\nglued\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
                                  "0 0 0 1 0 0 0 1 0 0 0 1CELLS 1 5\n400 0 1 2 3\nCELL_TYPES 1\n10\n");
    RunResult glued = info_run(dir / "glued.vtk");
    EXPECT_TRUE(rejects(glued, "glued.vtk"));
    EXPECT_TRUE(err_has_all(glued, {"cell 0 claims 400 points"}));
    // Numbers with a '+', which VTK reads as istream does ("2+3" is 2, then 3; found by the fuzzer).
    write_text(dir / "plus.vtk", "# vtk DataFile Version 3.0\nplus\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
                                 "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS +2 +10\n4 0 1 2+3\n+400 0 1 2 3\nCELL_TYPES 2\n10 10\n");
    RunResult plus = info_run(dir / "plus.vtk");
    EXPECT_TRUE(rejects(plus, "plus.vtk"));
    EXPECT_TRUE(err_has_all(plus, {"CELLS 2 10", "cell 1 claims 400 points"}));
    // A file that ends after its title (found by the fuzzer: the search began past the end).
    write_text(dir / "title_only.vtk", "# vtk DataFile Version 3.0\ncells 2 3");
    EXPECT_TRUE(rejects(info_run(dir / "title_only.vtk"), "title_only.vtk"));
}

TEST(info_cli_BadInput, ALegacyFieldBlockVtkCannotReadIsRefusedBeforeReading) {
    // Found by tests/fuzz/fuzz_mesh: where VTK cannot read a FIELD block's header or an array's
    // type before the point data, vtkUnstructuredGridReader dereferences the field data it did
    // not get (SIGSEGV).
    TempDir dir;
    // Field data as VTK writes it (a double and an int array, in the geometry) loads, ascii and
    // binary, in the 4.2 and 5.1 layouts.
    Grid g = hex_block(2, 1, 1);
    auto time = vtkSmartPointer<vtkDoubleArray>::New();
    time->SetName("TIME");
    time->InsertNextValue(0.5);
    auto cycle = vtkSmartPointer<vtkIntArray>::New();
    cycle->SetName("fieldCycle");  // a name that starts like the keyword
    cycle->SetNumberOfComponents(2);
    cycle->InsertNextTuple2(3, 4);
    g->GetFieldData()->AddArray(time);
    g->GetFieldData()->AddArray(cycle);
    auto writer = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
    writer->SetInputData(g);
    for (int version : {vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_4_2, vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_5_1}) {
        writer->SetFileVersion(version);
        for (bool binary : {false, true}) {
            const std::string file = dir / ("field_" + std::to_string(version) + (binary ? "_binary.vtk" : "_ascii.vtk"));
            writer->SetFileName(file.c_str());
            if (binary) writer->SetFileTypeToBinary(); else writer->SetFileTypeToASCII();
            ASSERT_EQ(writer->Write(), 1);
            ASSERT_NE(slurp(file).find("FIELD FieldData 2"), std::string::npos);
            RunResult r = info_run(file);
            EXPECT_EQ(r.code, 0) << file << r.describe();
        }
    }
    const std::string head = "# vtk DataFile Version 3.0\nfield\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    const std::string tet = "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
    const std::pair<std::string, std::vector<std::string>> cases[] = {
        {head + "FIELD FieldData\n", {"FIELD block on line 5", "ends where its number of arrays should be"}},
        {head + "FIELD FieldData 1\nTIME 1 1 quux\n0.5\n" + tet, {"FIELD block on line 5", "TIME", "'quux'"}},
        {head + "FIELD FieldData 1\nTIME 1 1 double\n" + tet, {"FIELD block on line 5", "'POINTS' as value 0"}},
        // The fuzzer's: the keyword glued to the last coordinate, with nothing after it.
        {head + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 0.field59045500\n", {"FIELD block on line 6", "has no name"}},
    };
    for (const auto& [text, words] : cases) {
        write_text(dir / "bad.vtk", text);
        RunResult r = info_run(dir / "bad.vtk");
        EXPECT_TRUE(rejects(r, "bad.vtk")) << text;
        for (const std::string& w : words) EXPECT_TRUE(err_has_all(r, {w})) << text;
    }
    // A FIELD block after POINT_DATA is VTK's to check: a name that starts like the keyword is
    // not one there.
    write_text(dir / "named.vtk", head + tet + "POINT_DATA 4\nSCALARS field_T float\nLOOKUP_TABLE default\n0 1 2 3\n");
    RunResult named = info_run(dir / "named.vtk");
    EXPECT_EQ(named.code, 0) << named.describe();
}

// Under this much address space, a file whose claims VTK allocates for fails its check instead
// of taking gigabytes of the machine's memory.
constexpr rlim_t bounded_memory = rlim_t(1) << 30;

TEST(info_cli_BadInput, ArraysClaimingMoreThanTheFileHoldsAreRefusedBeforeReading) {
    // VTK allocates for an array's claimed size before it reads a value: a 13 KB file claiming a
    // billion components grew past 7 GB, as did a billion arrays in a FIELD block of the data.
    TempDir dir;
    const std::string tet = "# vtk DataFile Version 3.0\nclaims\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
                            "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
    const std::pair<std::string, std::vector<std::string>> cases[] = {
        {"POINT_DATA 4\nFIELD FieldData 1000000000\nf 1 4 float\n0 1 2 3\n", {"FIELD block on line 12", "claims 1000000000 arrays"}},
        {"CELL_DATA 1\nFIELD FieldData 1\nf 1000000000 1 float\n0\n", {"FIELD block on line 12", "1000000000 components of array 'f'"}},
        {"POINT_DATA 4\nSCALARS field_T float 1000000000\nLOOKUP_TABLE default\n0 1 2 3\n", {"SCALARS on line 12", "claims 1000000000 components"}},
    };
    for (const auto& [data, words] : cases) {
        write_text(dir / "bad.vtk", tet + data);
        RunResult r = run({"info", dir / "bad.vtk"}, bad_input_timeout_s, bounded_memory);
        EXPECT_TRUE(rejects(r, "bad.vtk")) << data;
        for (const std::string& w : words) EXPECT_TRUE(err_has_all(r, {w})) << data;
    }
    Grid grid = hex_block(3, 2, 2);
    auto velocity = vtkSmartPointer<vtkDoubleArray>::New();
    velocity->SetName("U");
    velocity->SetNumberOfComponents(3);
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) velocity->InsertNextTuple3(double(i), 0.0, 1.0);
    grid->GetPointData()->AddArray(velocity);
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetInputData(grid);
    writer->SetCompressorTypeToNone();
    for (int mode : {vtkXMLWriter::Ascii, vtkXMLWriter::Binary, vtkXMLWriter::Appended}) {
        SCOPED_TRACE(mode);
        const std::string good = dir / "good.vtu";
        writer->SetFileName(good.c_str());
        writer->SetDataMode(mode);
        ASSERT_EQ(writer->Write(), 1);
        std::string text = slurp(good);
        const std::string from = "Name=\"U\" NumberOfComponents=\"3\"";
        ASSERT_NE(text.find(from), std::string::npos);
        text.replace(text.find(from), from.size(), "Name=\"U\" NumberOfComponents=\"1000000000\"");
        write_text(dir / "bad.vtu", text);
        RunResult r = run({"info", dir / "bad.vtu"}, bad_input_timeout_s, bounded_memory);
        EXPECT_TRUE(rejects(r, "bad.vtu"));
        EXPECT_TRUE(err_has_all(r, {"'U'", "NumberOfComponents=1000000000", "36 tuples"}));
    }
}

TEST(info_cli_BadInput, CellTypesFewerThanTheCellsAreRefused) {
    // VTK read a type for every cell, past the end of the shorter CELL_TYPES: a random type each run.
    TempDir dir;
    const std::string points = "DATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n";
    const std::string layouts[] = {
        "# vtk DataFile Version 3.0\nlegacy\nASCII\n" + points + "CELLS 2 10\n4 0 1 2 3\n4 0 1 2 3\nCELL_TYPES 1\n10\n",
        "# vtk DataFile Version 5.1\noffsets\nASCII\n" + points +
            "CELLS 3 8\nOFFSETS vtktypeint64\n0 4 8\nCONNECTIVITY vtktypeint64\n0 1 2 3 0 1 2 3\nCELL_TYPES 1\n10\n",
    };
    for (const std::string& text : layouts) {
        write_text(dir / "short.vtk", text);
        RunResult r = info_run(dir / "short.vtk");
        EXPECT_TRUE(rejects(r, "short.vtk")) << text;
        EXPECT_TRUE(err_has_all(r, {"CELL_TYPES lists 1 types for 2 cells"})) << text;
    }
}

TEST(info_cli_BadInput, ShortLegacySectionsAreNamedInOurWords) {
    // VTK's own warning ("Generic Warning: In .../vtkDataReader.cxx, line 1537 ...") reached the user.
    TempDir dir;
    write_text(dir / "short.vtk", "# vtk DataFile Version 3.0\nshort\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
                                  "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"
                                  "POINT_DATA 4\nSCALARS f float\nLOOKUP_TABLE default\n0 1\n");
    auto writer = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
    writer->SetInputData(hex_block(2, 1, 1));
    writer->SetFileName((dir / "whole.vtk").c_str());
    writer->SetFileTypeToBinary();
    ASSERT_EQ(writer->Write(), 1);
    const std::string whole = slurp(dir / "whole.vtk");
    write_text(dir / "short_binary.vtk", whole.substr(0, whole.size() - 3));  // inside the last array, "part"
    for (const std::string name : {"short.vtk", "short_binary.vtk"}) {
        RunResult r = info_run(dir / name);
        EXPECT_TRUE(rejects(r, name));
        EXPECT_TRUE(err_has_all(r, {name + ": a section ends before the values its header declares"}));
        EXPECT_EQ(r.err.find("Generic Warning"), std::string::npos) << r.describe();
        EXPECT_EQ(r.err.find("vtkDataReader"), std::string::npos) << r.describe();
    }
}

TEST(info_cli_BadInput, RandomBytesAreNotEchoedToTheTerminal) {
    TempDir dir;
    std::string bytes = "# vtk DataFile Version 3.0\nnoise\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 10 float\n";
    for (int i = 0; i < 4000; ++i) bytes += char((i * 7919 + 13) % 256);
    write_text(dir / "noise.vtk", bytes);
    RunResult r = info_run(dir / "noise.vtk");
    EXPECT_TRUE(rejects(r, "noise.vtk"));
    for (char c : r.err)
        if (!std::isprint(static_cast<unsigned char>(c)) && c != '\n') {
            ADD_FAILURE() << "stderr holds byte " << int(static_cast<unsigned char>(c)) << r.describe();
            break;
        }
}

TEST(info_cli_BadInput, ABrokenCompressionHeaderIsRefusedBeforeReading) {
    // Found by tests/fuzz/fuzz_mesh: a block count broken in a compressed array's header had
    // VTK's XML parser allocate gigabytes.
    TempDir dir;
    std::string bytes = slurp((shared / "flange/flange_000.vtu").string());
    size_t data = bytes.find('_', bytes.find("<AppendedData encoding=\"raw\"")) + 1;
    ASSERT_NE(data, std::string::npos + 1);
    const uint32_t blocks = 0x7FFFFFF0u;  // the first array's block count (UInt32 headers)
    std::memcpy(&bytes[data], &blocks, sizeof blocks);
    write_text(dir / "broken.vtu", bytes);
    RunResult r = info_run(dir / "broken.vtu");
    EXPECT_TRUE(rejects(r, "broken.vtu"));
    EXPECT_TRUE(err_has_all(r, {"appended data's block count", "does not fit"}));

    // Also found by it: no blocks, but a last block of 22,848 bytes, crashed the parser (SIGSEGV).
    // Inline (base64) arrays are held to the same rule.
    bytes = slurp((shared / "flange/flange_000.vtu").string());
    const uint32_t none = 0;
    std::memcpy(&bytes[data], &none, sizeof none);
    write_text(dir / "no_blocks.vtu", bytes);
    r = info_run(dir / "no_blocks.vtu");
    EXPECT_TRUE(rejects(r, "no_blocks.vtu"));
    EXPECT_TRUE(err_has_all(r, {"compression header is broken"}));

    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetInputData(hex_block(3, 2, 2));
    writer->SetFileName((dir / "inline.vtu").c_str());
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    ASSERT_EQ(writer->Write(), 1);
    std::string text = slurp(dir / "inline.vtu");
    size_t tag = text.find("format=\"binary\"");
    ASSERT_NE(tag, std::string::npos);
    size_t at = text.find_first_not_of(" \t\r\n", text.find('>', tag) + 1);
    text.replace(at, 6, "AAAAAA");  // the block count's first four bytes, and more, zero
    write_text(dir / "inline_broken.vtu", text);
    r = info_run(dir / "inline_broken.vtu");
    EXPECT_TRUE(rejects(r, "inline_broken.vtu"));
    EXPECT_TRUE(err_has_all(r, {"compression header is broken"}));
}

TEST(info_cli_BadInput, PvdTimestepsMustBeFiniteNumbers) {
    // VTK's attribute parsing reads all three as 0, which silently reorders a series.
    TempDir dir;
    write_vtu(tets(2), dir / "present.vtu");
    for (const std::string t : {"abc", "nan", "1e999"}) {
        SCOPED_TRACE(t);
        const std::string file = dir / "series.pvd";
        std::string text = pvd({{0.0, "present.vtu"}, {1.0, "present.vtu"}});
        text.replace(text.find("timestep=\"1\""), 12, "timestep=\"" + t + "\"");
        write_text(file, text);
        RunResult r = info_run(file);
        EXPECT_TRUE(rejects(r, "series.pvd"));
        EXPECT_TRUE(err_has_all(r, {"\"" + t + "\"", "not a finite number"}));
    }
}

TEST(info_cli_Points, HugeAndTinyMeshesAreNamedAndFarOnesAreNot) {
    TempDir dir;
    // Far from zero is no longer a problem: points are taken relative to an origin in double.
    for (const auto& [name, scale, offset, words] :
         std::vector<std::tuple<std::string, double, double, std::string>>{{"huge", 1e14, 0.0, "across"},
                                                                          {"tiny", 1e-14, 0.0, "across"},
                                                                          {"far", 1.0, 1e15, ""}}) {
        SCOPED_TRACE(name);
        Grid g = hex_block(2, 2, 1);
        for (vtkIdType i = 0; i < g->GetNumberOfPoints(); ++i) {
            double p[3];
            g->GetPoint(i, p);
            g->GetPoints()->SetPoint(i, p[0] * scale + offset, p[1] * scale, p[2] * scale);
        }
        const std::string file = dir / (name + ".vtu");
        write_vtu(g, file);
        RunResult r = info_run(file);
        EXPECT_TRUE(exits_with(r, 0));
        if (words.empty()) EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.describe();
        else EXPECT_TRUE(err_has_all(r, {words, "rescale"}));
    }
}

TEST(info_cli_BadInput, PvdListingAMissingFile) {
    TempDir dir;
    write_vtu(tets(2), dir / "present.vtu");
    {
        SCOPED_TRACE("missing file at timestep 1");
        const std::string file = dir / "later.pvd";
        write_text(file, pvd({{0.0, "present.vtu"}, {1.0, "absent_later.vtu"}}));
        RunResult r = info_run(file);
        EXPECT_TRUE(rejects(r, "absent_later.vtu"));
    }
    {
        SCOPED_TRACE("missing file at timestep 0");
        const std::string file = dir / "first.pvd";
        write_text(file, pvd({{0.0, "absent_first.vtu"}, {1.0, "present.vtu"}}));
        RunResult r = info_run(file);
        EXPECT_TRUE(rejects(r, "absent_first.vtu"));
    }
}

TEST(info_cli_BadInput, UnknownExtension) {
    TempDir dir;
    const std::string file = dir / "x.stl";
    write_text(file, "solid x\nendsolid x\n");
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "x.stl"));
    EXPECT_TRUE(err_has_all(r, {".stl"}));
}

TEST(info_cli_BadInput, CellReferringToAPointBeyondThePointCount) {
    TempDir dir;
    const std::string file = dir / "bad_id.vtk";
    write_text(file,
               "# vtk DataFile Version 3.0\n"
               "a tetrahedron that refers to point 7 of 4\n"
               "ASCII\n"
               "DATASET UNSTRUCTURED_GRID\n"
               "POINTS 4 float\n"
               "0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
               "CELLS 1 5\n"
               "4 0 1 2 7\n"
               "CELL_TYPES 1\n"
               "10\n");
    RunResult r = info_run(file);
    EXPECT_TRUE(rejects(r, "bad_id.vtk"));
    EXPECT_TRUE(err_has_all(r, {"point 7"}));
}

// ---------------------------------------------------------------------------------------------
// Formats and cell kinds the shared datasets do not cover

TEST(info_cli_Formats, MultiblockBlocksBecomeOneClusterEach) {
    TempDir dir;
    auto tree = vtkSmartPointer<vtkMultiBlockDataSet>::New();
    tree->SetNumberOfBlocks(2);
    tree->SetBlock(0, tets(2));
    tree->SetBlock(1, hex_block(3, 3, 2));
    const std::string file = dir / "blocks.vtm";
    auto writer = vtkSmartPointer<vtkXMLMultiBlockDataWriter>::New();
    writer->SetInputData(tree);
    writer->SetFileName(file.c_str());
    ASSERT_EQ(writer->Write(), 1) << "could not write " << file;

    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    const std::string where = "\n  file: " + file + r.describe();
    EXPECT_EQ(j.value("pieces", 0), 2) << where;
    ASSERT_EQ(j["clusters"].size(), 2u) << where;
    EXPECT_EQ(j["clusters"][0]["cells"].value("tetra", uint64_t(0)), 2u) << where;
    EXPECT_EQ(j["clusters"][0].value("points", uint64_t(0)), 5u) << where;
    EXPECT_EQ(j["clusters"][1]["cells"].value("hexahedron", uint64_t(0)), 18u) << where;
    EXPECT_EQ(j["clusters"][1].value("points", uint64_t(0)), 48u) << where;
    EXPECT_EQ(j.value("cell_count", uint64_t(0)), 20u) << where;
}

TEST(info_cli_Formats, VoxelCountsAsHexahedron) {
    TempDir dir;
    const std::string file = dir / "voxel.vtu";
    // VTK_VOXEL orders its points x fastest, then y, then z: not the hexahedron's order.
    Grid g = grid_with_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1},
                               {2, 0, 0}, {2, 1, 0}, {2, 0, 1}, {2, 1, 1}});
    vtkIdType voxel[8] = {0, 1, 2, 3, 4, 5, 6, 7}, hex[8] = {1, 8, 9, 3, 5, 10, 11, 7};
    g->InsertNextCell(VTK_VOXEL, 8, voxel);
    g->InsertNextCell(VTK_HEXAHEDRON, 8, hex);  // shares the voxel's x = 1 face
    write_vtu(g, file);
    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    const std::string where = "\n  file: " + file + r.describe();
    EXPECT_EQ(j["cells"].value("hexahedron", uint64_t(0)), 2u) << where;
    EXPECT_EQ(j.value("skipped_cells", uint64_t(1)), 0u) << where;
    EXPECT_EQ(j.value("inverted_cells", uint64_t(1)), 0u) << where;
    EXPECT_EQ(j.value("degenerate_cells", uint64_t(1)), 0u) << where;
    // Two unit cubes side by side: 10 boundary quads, the shared face matched.
    EXPECT_EQ(j.value("shell_triangles", uint64_t(0)), 20u) << where;
}

TEST(info_cli_Formats, ReWoundAndDegenerateCellsAreCounted) {
    TempDir dir;
    const std::string file = dir / "orientation.vtu";
    Grid g = grid_with_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}, {6, 1, 0},
                               {9, 0, 0}, {10, 0, 0}, {9, 1, 0}, {9, 0, 1}});
    vtkIdType positive[4] = {0, 1, 2, 3}, flat[4] = {4, 5, 6, 7}, inverted[4] = {8, 10, 9, 11};
    g->InsertNextCell(VTK_TETRA, 4, positive);
    g->InsertNextCell(VTK_TETRA, 4, flat);      // four points in the plane z = 0
    g->InsertNextCell(VTK_TETRA, 4, inverted);  // v1 and v2 swapped: alone, it is re-wound
    write_vtu(g, file);
    json j;
    RunResult r;
    ASSERT_TRUE(info_json({file}, j, &r));
    const std::string where = "\n  file: " + file + r.describe();
    EXPECT_EQ(j["cells"].value("tetra", uint64_t(0)), 3u) << where;
    EXPECT_EQ(j["rewound_cells"].value("tetra", uint64_t(0)), 1u) << where;
    EXPECT_EQ(j.value("inverted_cells", uint64_t(1)), 0u) << where;
    EXPECT_EQ(j.value("degenerate_cells", uint64_t(0)), 1u) << where;
}

// ---------------------------------------------------------------------------------------------
// 6. The command line

TEST(info_cli_Usage, HelpExitsZero) {
    RunResult r = run({"--help"}, 60);
    EXPECT_TRUE(exits_with(r, 0));
    EXPECT_NE(r.out.find("info"), std::string::npos) << "--help does not list the info subcommand" << r.describe()
                                                     << "\n  stdout:\n" << r.out;
}

TEST(info_cli_Usage, InfoHelpListsItsOptions) {
    RunResult r = run({"info", "--help"}, 60);
    EXPECT_TRUE(exits_with(r, 0));
    for (const char* option : {"--json", "--field", "--cluster-array", "--partition"})
        EXPECT_NE(r.out.find(option), std::string::npos)
            << "info --help does not list " << option << r.describe() << "\n  stdout:\n" << r.out;
}

TEST(info_cli_Usage, NoSubcommandFails) {
    RunResult r = run({}, 60);
    EXPECT_TRUE(exits_nonzero(r));
}

TEST(info_cli_Usage, BadOptionsFail) {
    const std::string file = (shared / "spx.vtk").string();
    EXPECT_TRUE(exits_nonzero(run({"info"}, 60)));                                // no FILE
    EXPECT_TRUE(exits_nonzero(run({"info", file, "--partition", "0"}, 60)));      // not positive
    EXPECT_TRUE(exits_nonzero(run({"info", file, "--no-such-option"}, 60)));      // unknown option
}

}  // namespace
