#include "renderer/mesh/vtk_io.h"

#include "renderer/mesh/cgns_checks.h"
#include "renderer/mesh/dataset.h"
#include "renderer/mesh/file_checks.h"
#include "renderer/mesh/netcdf_size.h"
#include "renderer/mesh/progress.h"

#include <vtkCGNSReader.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkCompositeDataIterator.h>
#include <vtkExodusIIReader.h>
#include <vtkFLUENTReader.h>
#include <vtkGenericEnSightReader.h>
#include <vtkInformation.h>
#include <vtkLogger.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkObjectFactory.h>
#include <vtkOpenFOAMReader.h>
#include <vtkOutputWindow.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLPUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <new>
#include <regex>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace sm {
namespace {

// VTK reports reader failures on its output window, not to the caller. This window keeps them
// so that a failure becomes an InputError that names the file.
class CapturingWindow : public vtkOutputWindow {
public:
    static CapturingWindow* New();
    vtkTypeMacro(CapturingWindow, vtkOutputWindow);
    void DisplayText(const char* text) override { warnings.emplace_back(text); }
    void DisplayErrorText(const char* text) override { errors.emplace_back(text); }
    void DisplayWarningText(const char* text) override { warnings.emplace_back(text); }
    void DisplayGenericWarningText(const char* text) override { warnings.emplace_back(text); }
    void DisplayDebugText(const char*) override {}
    std::vector<std::string> errors;
    std::vector<std::string> warnings;
};
vtkStandardNewMacro(CapturingWindow);

CapturingWindow& vtk_messages() {
    static vtkSmartPointer<CapturingWindow> window = [] {
        auto w = vtkSmartPointer<CapturingWindow>::New();
        vtkOutputWindow::SetInstance(w);
        // The logger would print the same messages again, unasked, in its own format.
        vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
        return w;
    }();
    return *window;
}

// VTK's messages start with the source file and line, and the object's address or "Generic
// Warning" on a line of its own; keep what it says.
std::string vtk_text(const std::string& message) {
    std::string text = message;
    size_t at = text.rfind("): ");
    if (text.rfind("Generic ", 0) == 0 && text.find('\n') != std::string::npos) text = text.substr(text.find('\n') + 1);
    else if (at != std::string::npos) text = text.substr(at + 3);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    // A reader quotes the bytes it choked on; binary ones would garble the terminal.
    for (char& c : text)
        if (!std::isprint(static_cast<unsigned char>(c))) c = c == '\n' ? ' ' : '?';
    if (text.size() > 300) text = text.substr(0, 300) + "...";
    return text;
}

void begin_read() {
    vtk_messages().errors.clear();
    vtk_messages().warnings.clear();
}

void end_read(const std::string& file) {
    CapturingWindow& w = vtk_messages();
    std::set<std::string> seen;
    for (const std::string& warning : w.warnings) {
        std::string text = vtk_text(warning);
        // Files written by other VTK programs name information keys of modules we do not link
        // (vtkMultiBlockPLOT3DReader::INTERMEDIATE_RESULT); the data is unaffected.
        if (text.find("Could not locate key") != std::string::npos) continue;
        // The legacy reader reports data it could not read as a warning and goes on with less;
        // its own words for a short section name neither the section nor the cause.
        if (text.find("Error reading ascii data") != std::string::npos || text.find("Error reading binary data") != std::string::npos)
            throw InputError(file + ": a section ends before the values its header declares: a truncated or edited file");
        if (text.find("Error reading") != std::string::npos) throw InputError(file + ": " + text);
        if (seen.insert(text).second) Progress::warn(file + ": " + text);
    }
    if (!w.errors.empty()) throw InputError(file + ": " + vtk_text(w.errors.front()));
}

void on_progress(vtkObject* caller, unsigned long, void* client, void*) {
    static_cast<Progress*>(client)->update(static_cast<vtkAlgorithm*>(caller)->GetProgress());
}

void observe(vtkAlgorithm* reader, Progress& progress) {
    auto callback = vtkSmartPointer<vtkCallbackCommand>::New();
    callback->SetCallback(on_progress);
    callback->SetClientData(&progress);
    reader->AddObserver(vtkCommand::ProgressEvent, callback);
}

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

// An OpenFOAM case directory: what a solver or decomposePar leaves.
bool is_foam_case(const std::string& path) {
    std::error_code ec;
    const fs::path dir(path);
    return fs::is_directory(dir, ec) && (fs::is_directory(dir / "constant" / "polyMesh", ec) || fs::is_directory(dir / "processor0", ec));
}

Format format_of(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec) && !is_foam_case(path))
        throw InputError(path + ": is a directory, neither a mesh file nor an OpenFOAM case (which has constant/polyMesh or "
                         "processor directories)");
    std::string ext = lower_extension(path);
    if (ext == ".vtu") return Format::Vtu;
    if (ext == ".vtk") return Format::LegacyVtk;
    if (ext == ".pvtu") return Format::Pvtu;
    if (ext == ".vtm") return Format::Vtm;
    if (ext == ".pvd") return Format::Pvd;
    if (ext == ".e" || ext == ".ex2" || ext == ".exo" || ext == ".g") return Format::Exodus;
    if (ext == ".case") return Format::EnSight;
    if (ext == ".foam" || is_foam_case(path)) return Format::OpenFoam;
    if (ext == ".cgns") return Format::Cgns;
    if (ext == ".cas") return Format::Fluent;
    throw InputError(path + ": unknown format '" + ext +
                     "'; shellmarch reads .vtu, .vtk (legacy), .pvtu, .vtm, .pvd, Exodus II (.e, .ex2, .exo, .g), EnSight (.case), "
                     "OpenFOAM cases (a .foam file, or the case directory), CGNS (.cgns) and Fluent (.cas, with its .dat)");
}

void check_file(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
    if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a mesh file");
    // A FIFO or a device would block the reader or never end.
    if (!fs::is_regular_file(path, ec)) throw InputError(path + ": not a regular file (a FIFO, socket or device); give a mesh file");
    if (fs::file_size(path, ec) == 0) throw InputError(path + ": the file is empty");
}

vtkSmartPointer<vtkUnstructuredGrid> keep(vtkUnstructuredGrid* output) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->ShallowCopy(output);
    return grid;
}

using Emit = std::function<void(const std::string& name, vtkUnstructuredGrid* grid)>;

// The unstructured-grid leaves of a multiblock tree; other leaves are skipped with a warning.
void add_leaves(vtkMultiBlockDataSet* tree, const std::string& file, const Emit& emit) {
    vtkSmartPointer<vtkCompositeDataIterator> it;
    it.TakeReference(tree->NewIterator());
    uint block = 0;
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem(), ++block) {
        vtkDataObject* leaf = it->GetCurrentDataObject();
        std::string name = file + " block " + std::to_string(block);
        if (vtkInformation* meta = it->GetCurrentMetaData(); meta && meta->Has(vtkCompositeDataSet::NAME())) {
            name = file + " block '" + meta->Get(vtkCompositeDataSet::NAME()) + "'";
        }
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(leaf)) {
            emit(name, grid);
        } else if (leaf) {
            Progress::warn(name + " is a " + leaf->GetClassName() + ", not an unstructured grid: skipped");
        }
    }
}

// The timesteps a time-aware reader lists once its information is updated; one at 0 where it
// lists none.
std::vector<double> reader_times(vtkAlgorithm* reader) {
    vtkInformation* info = reader->GetOutputInformation(0);
    std::vector<double> times;
    if (info->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS())) {
        const double* t = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
        times.assign(t, t + info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
    }
    if (times.empty()) times.push_back(0.0);
    return times;
}

// ---------------------------------------------------------------------------------------------
// CGNS: check_cgns walks the file first (and refuses structured zones); then VTK's reader reads
// every base of cell dimension 3, with every vertex and cell-centred solution, at the step's time.
// Its tree is bases, then zones.

vtkSmartPointer<vtkCGNSReader> cgns_reader(const std::string& path, const CgnsLayout& layout) {
    auto reader = vtkSmartPointer<vtkCGNSReader>::New();
    reader->SetController(nullptr);  // not VTK's processes: our ranks choose among the zones
    reader->DistributeBlocksOff();
    reader->LoadBndPatchOff();
    reader->SetFileName(path.c_str());
    begin_read();
    reader->UpdateInformation();
    end_read(path);
    reader->EnableAllBases();
    for (const std::string& base : layout.surface_bases) reader->SetBaseArrayStatus(base.c_str(), 0);
    reader->EnableAllPointArrays();
    reader->EnableAllCellArrays();
    return reader;
}

// Each zone a piece, named by its zone (and its base, where the file has several).
void read_cgns(const std::string& path, size_t step, Progress& progress, const Emit& emit) {
    const CgnsLayout layout = check_cgns(path);
    vtkSmartPointer<vtkCGNSReader> reader = cgns_reader(path, layout);
    observe(reader, progress);
    begin_read();
    reader->UpdateTimeStep(layout.times.at(step));
    end_read(path);
    auto* bases = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
    if (!bases) throw InputError(path + ": the CGNS reader returned no bases");
    const std::string file = fs::path(path).filename().string();
    auto name_of = [](vtkMultiBlockDataSet* tree, unsigned i) {
        vtkInformation* meta = tree->HasMetaData(i) ? tree->GetMetaData(i) : nullptr;
        return meta && meta->Has(vtkCompositeDataSet::NAME()) ? std::string(meta->Get(vtkCompositeDataSet::NAME())) : std::to_string(i);
    };
    for (unsigned b = 0; b < bases->GetNumberOfBlocks(); ++b) {
        auto* zones = vtkMultiBlockDataSet::SafeDownCast(bases->GetBlock(b));
        if (!zones) continue;
        const std::string base = bases->GetNumberOfBlocks() > 1 ? name_of(bases, b) + "/" : "";
        for (unsigned z = 0; z < zones->GetNumberOfBlocks(); ++z) {
            const std::string name = file + " zone '" + base + name_of(zones, z) + "'";
            vtkDataObject* zone = zones->GetBlock(z);
            if (auto* grid = vtkUnstructuredGrid::SafeDownCast(zone)) emit(name, grid);
            else if (zone) throw InputError(name + " is a " + zone->GetClassName() + ", not an unstructured grid");
        }
    }
}

Series open_cgns(const std::string& path) {
    const CgnsLayout layout = check_cgns(path);
    for (const std::string& base : layout.surface_bases)
        Progress::warn(path + ": base '" + base + "' has cells of dimension below 3 (a surface or curve mesh): skipped");
    if (layout.zones == 0) throw InputError(path + ": its bases of cell dimension 3 hold no zone");
    return {path, Format::Cgns, layout.times, {}};
}

// ---------------------------------------------------------------------------------------------
// Fluent: VTK's reader of a .cas and the .dat beside it (the same name), every cell zone a block
// over all of the case's points, its cell data the .dat's. One time: the .dat's.

std::string fluent_data(const std::string& path) { return path.substr(0, path.size() - 3) + "dat"; }

// The grid with only the points its cells use, renumbered in order; its cell data kept.
vtkSmartPointer<vtkUnstructuredGrid> used_points_only(vtkUnstructuredGrid* grid) {
    std::vector<vtkIdType> number(size_t(grid->GetNumberOfPoints()), -1);
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataType(grid->GetPoints() ? grid->GetPoints()->GetDataType() : VTK_DOUBLE);
    auto used = vtkSmartPointer<vtkUnstructuredGrid>::New();
    used->AllocateExact(grid->GetNumberOfCells(), grid->GetCells() ? grid->GetCells()->GetNumberOfConnectivityIds() : 0);
    std::vector<vtkIdType> ids;
    for (vtkIdType i = 0; i < grid->GetNumberOfCells(); ++i) {
        vtkIdType n;
        const vtkIdType* cell;
        grid->GetCellPoints(i, n, cell);
        ids.assign(cell, cell + n);
        for (vtkIdType& id : ids) {
            if (id < 0 || id >= vtkIdType(number.size())) continue;  // convert_piece names it
            if (number[size_t(id)] < 0) number[size_t(id)] = points->InsertNextPoint(grid->GetPoint(id));
            id = number[size_t(id)];
        }
        used->InsertNextCell(grid->GetCellType(i), n, ids.data());
    }
    used->SetPoints(points);
    used->GetCellData()->ShallowCopy(grid->GetCellData());
    return used;
}

// The case's cell zones as VTK's reader orders its blocks (by their first cell), each named by its
// id and, where a zone section (39 or 45) gives one, its name: "cell zone 3 'fluid-2'". Read from
// the section headers, which are text in binary cases too.
std::vector<std::string> fluent_zone_names(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::map<long, long> first_cell;  // zone id -> its first cell
    std::map<long, std::string> names;
    std::string line;
    // A section starts a line; its header's words are read whatever follows them.
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string section, id, first, type, name;
        words >> section >> id;
        if (id.empty() || id[0] != '(') continue;
        id = id.substr(1);
        try {
            if (section == "(12" || section == "(2012" || section == "(3012") {
                words >> first;
                const long zone = std::stol(id, nullptr, 16);
                if (zone != 0 && !first_cell.count(zone)) first_cell[zone] = std::stol(first, nullptr, 16);
            } else if (section == "(39" || section == "(45") {
                words >> type >> name;
                name = name.substr(0, name.find_first_of("()"));
                if (!name.empty()) names[std::stol(id)] = name;
            }
        } catch (const std::exception&) {  // not a header of these sections after all
        }
    }
    std::vector<std::pair<long, long>> order;
    for (auto [id, first] : first_cell) order.push_back({first, id});
    std::sort(order.begin(), order.end());
    std::vector<std::string> zones;
    for (auto [first, id] : order)
        zones.push_back("cell zone " + std::to_string(id) + (names.count(id) ? " '" + names[id] + "'" : ""));
    return zones;
}

void read_fluent(const std::string& path, Progress& progress, const Emit& emit) {
    auto reader = vtkSmartPointer<vtkFLUENTReader>::New();
    observe(reader, progress);
    reader->SetFileName(path.c_str());
    const bool data = fs::is_regular_file(fluent_data(path));
    begin_read();
    reader->UpdateInformation();
    // Without its .dat the case is read as a mesh: VTK's reader says so as an error.
    if (!data) {
        vtk_messages().errors.clear();
        vtk_messages().warnings.clear();
    }
    end_read(path);
    reader->EnableAllCellArrays();
    begin_read();
    reader->Update();
    end_read(path);
    auto* zones = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
    if (!zones) throw InputError(path + ": the Fluent reader returned no cell zones");
    const std::string file = fs::path(path).filename().string();
    std::vector<std::string> names = fluent_zone_names(path);
    if (names.size() != zones->GetNumberOfBlocks()) names.clear();
    for (unsigned z = 0; z < zones->GetNumberOfBlocks(); ++z)
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(zones->GetBlock(z)))
            emit(file + " " + (names.empty() ? "block " + std::to_string(z) : names[z]),
                 zones->GetNumberOfBlocks() > 1 ? used_points_only(grid).Get() : grid);
}

// Hands each piece of the file to visit as it is read, numbered from first_piece on; returns how
// many there were. wanted: by piece number; empty: every piece. Unwanted .pvtu pieces are not
// read at all; in other formats they go as soon as their file is read.
size_t read_file(const std::string& path, Format format, size_t step, Progress& progress, const std::vector<bool>& wanted,
                 size_t first_piece, const PieceVisitor& visit) {
    auto is_wanted = [&](size_t i) { return wanted.empty() || (i < wanted.size() && wanted[i]); };
    check_file(path);
    check_claimed_sizes(path, format);
    std::string file = fs::path(path).filename().string();
    progress.stage("reading " + file);
    size_t count = 0;
    Emit emit = [&](const std::string& name, vtkUnstructuredGrid* grid) {
        size_t index = first_piece + count++;
        Piece piece{name, grid && is_wanted(index) ? keep(grid) : nullptr};
        visit(index, piece);
    };
    begin_read();
    switch (format) {
        case Format::Vtu: {
            auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
            observe(reader, progress);
            reader->SetFileName(path.c_str());
            reader->Update();
            end_read(path);
            emit(file, reader->GetOutput());
            break;
        }
        case Format::LegacyVtk: {
            auto reader = vtkSmartPointer<vtkUnstructuredGridReader>::New();
            observe(reader, progress);
            reader->SetFileName(path.c_str());
            if (!reader->IsFileUnstructuredGrid()) {
                end_read(path);
                throw InputError(path + ": not a legacy VTK unstructured grid (shellmarch needs DATASET UNSTRUCTURED_GRID)");
            }
            reader->Update();
            end_read(path);
            emit(file, reader->GetOutput());
            break;
        }
        case Format::Pvtu: {
            auto reader = vtkSmartPointer<vtkXMLPUnstructuredGridReader>::New();
            observe(reader, progress);
            reader->SetFileName(path.c_str());
            reader->UpdateInformation();
            end_read(path);
            int n = reader->GetNumberOfPieces();
            if (n <= 0) throw InputError(path + ": the file lists no pieces");
            for (int i = 0; i < n; ++i) {
                std::string name = file + " piece " + std::to_string(i);
                if (!is_wanted(first_piece + size_t(i))) {
                    emit(name, nullptr);
                    continue;
                }
                begin_read();
                reader->UpdatePiece(i, n, 0);
                end_read(path + " piece " + std::to_string(i));
                emit(name, reader->GetOutput());
            }
            break;
        }
        case Format::Vtm: {
            auto reader = vtkSmartPointer<vtkXMLMultiBlockDataReader>::New();
            observe(reader, progress);
            reader->SetFileName(path.c_str());
            reader->Update();
            end_read(path);
            auto* tree = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
            if (!tree) throw InputError(path + ": not a multiblock dataset");
            add_leaves(tree, file, emit);
            break;
        }
        case Format::Exodus: {
            auto reader = vtkSmartPointer<vtkExodusIIReader>::New();
            observe(reader, progress);
            reader->SetFileName(path.c_str());
            reader->UpdateInformation();
            end_read(path);
            reader->SetAllArrayStatus(vtkExodusIIReader::NODAL, 1);
            reader->SetAllArrayStatus(vtkExodusIIReader::ELEM_BLOCK, 1);
            reader->GenerateObjectIdCellArrayOff();
            reader->GenerateGlobalElementIdArrayOff();
            reader->GenerateGlobalNodeIdArrayOff();
            reader->SetTimeStep(int(step));
            begin_read();
            reader->Update();
            end_read(path);
            auto* tree = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
            if (!tree) throw InputError(path + ": the Exodus reader returned no blocks");
            add_leaves(tree, file, emit);
            break;
        }
        case Format::EnSight: {
            // Every part a block, every variable read; a timestep by its time, as the case file lists them.
            auto reader = vtkSmartPointer<vtkGenericEnSightReader>::New();
            observe(reader, progress);
            reader->SetCaseFileName(path.c_str());
            reader->ReadAllVariablesOn();
            reader->UpdateInformation();
            end_read(path);
            std::vector<double> times = reader_times(reader);
            begin_read();
            reader->UpdateTimeStep(times.at(step));
            end_read(path);
            auto* tree = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
            if (!tree) throw InputError(path + ": the EnSight reader returned no parts");
            add_leaves(tree, file, emit);
            break;
        }
        case Format::Cgns:
            read_cgns(path, step, progress, emit);
            break;
        case Format::Fluent:
            read_fluent(path, progress, emit);
            break;
        case Format::Pvd:
            throw InputError(path + ": a .pvd may not list another .pvd");
        case Format::OpenFoam:
            throw InputError(path + ": a .pvd may not list an OpenFOAM case");
    }
    progress.done();
    if (count == 0) throw InputError(path + ": holds no unstructured grid");
    return count;
}

Series open_pvd(const std::string& path) {
    auto parser = vtkSmartPointer<vtkXMLDataParser>::New();
    parser->SetFileName(path.c_str());
    begin_read();
    int ok = parser->Parse();
    vtk_messages().warnings.clear();
    end_read(path);
    vtkXMLDataElement* root = parser->GetRootElement();
    if (!ok || !root) throw InputError(path + ": not a readable XML file");
    vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
    if (!collection) throw InputError(path + ": no <Collection> element: not a .pvd time series");
    std::map<double, std::vector<std::string>> steps;
    fs::path dir = fs::path(path).parent_path();
    for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
        vtkXMLDataElement* entry = collection->GetNestedElement(i);
        if (std::string(entry->GetName()) != "DataSet") continue;
        const char* file = entry->GetAttribute("file");
        if (!file) throw InputError(path + ": <DataSet> entry " + std::to_string(i) + " has no file attribute");
        // VTK's own attribute parsing reads "abc" and "nan" as 0; a time must be a finite number.
        double time = 0.0;
        if (const char* text = entry->GetAttribute("timestep")) {
            char* end = nullptr;
            time = std::strtod(text, &end);
            while (end && std::isspace(static_cast<unsigned char>(*end))) ++end;
            if (end == text || *end != '\0' || !std::isfinite(time))
                throw InputError(path + ": <DataSet> entry " + std::to_string(i) + " has timestep \"" + text + "\", not a finite number");
        }
        std::string step_file = (dir / file).string();
        if (format_of(step_file) == Format::Pvd) throw InputError(path + ": a .pvd may not list another .pvd");
        steps[time].push_back(step_file);
    }
    if (steps.empty()) throw InputError(path + ": the collection lists no datasets");
    Series series{path, Format::Pvd, {}, {}};
    for (auto& [time, files] : steps) {
        series.times.push_back(time);
        series.files.push_back(files);
    }
    return series;
}

// The timesteps a time-aware reader of the file lists, reading its information only.
template <class Reader>
std::vector<double> listed_times(const std::string& path, void (Reader::*set_file)(const char*)) {
    auto reader = vtkSmartPointer<Reader>::New();
    (reader.Get()->*set_file)(path.c_str());
    begin_read();
    reader->UpdateInformation();
    end_read(path);
    return reader_times(reader);
}


// ---------------------------------------------------------------------------------------------
// OpenFOAM: a case is a directory, named by itself or by an (empty) .foam marker in it. VTK's
// reader opens any directory laid out as a case, and a processor directory is one: each is read
// by a reader of its own, so that a rank reads only its own processors.

fs::path foam_root(const std::string& path) {
    std::error_code ec;
    fs::path root = fs::is_directory(path, ec) ? fs::path(path) : fs::path(path).parent_path();
    return root.empty() ? fs::path(".") : root;
}

// The reader of one case directory: the internal mesh alone, cell fields averaged to the points
// as ParaView does, and polyhedra left whole for convert_piece to decompose.
vtkSmartPointer<vtkOpenFOAMReader> foam_reader(const fs::path& dir, const std::string& name) {
    auto reader = vtkSmartPointer<vtkOpenFOAMReader>::New();
    // The reader takes the case from the file's directory; the file itself need not exist.
    reader->SetFileName((dir / "shellmarch.foam").c_str());
    reader->CreateCellToPointOn();
    reader->DecomposePolyhedraOff();
    reader->ReadZonesOff();
    begin_read();
    reader->UpdateInformation();
    end_read(name);
    reader->DisableAllPatchArrays();
    reader->SetPatchArrayStatus("internalMesh", 1);
    reader->DisableAllLagrangianArrays();
    return reader;
}

// decomposeParDict's numberOfSubdomains; -1 where the case has none.
long foam_subdomains(const fs::path& root) {
    std::ifstream in(root / "system" / "decomposeParDict");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::smatch m;
    static const std::regex entry(R"((^|[\s;])numberOfSubdomains\s+([0-9]+)\s*;)");
    return std::regex_search(text, m, entry) ? std::stol(m[2]) : -1;
}

// The processorN directories in order of N: numbered from 0 with none missing, and as many as
// decomposeParDict asks for where it says.
std::vector<std::string> foam_processors(const std::string& path, const fs::path& root) {
    std::map<long, fs::path> found;
    bool collated = false;
    std::error_code ec;
    static const std::regex uncollated("processor([0-9]+)");
    for (const fs::directory_entry& entry : fs::directory_iterator(root, ec)) {
        std::string name = entry.path().filename().string();
        std::smatch m;
        if (!entry.is_directory(ec)) continue;
        if (std::regex_match(name, m, uncollated)) found[std::stol(m[1])] = entry.path();
        else if (name.rfind("processors", 0) == 0) collated = true;
    }
    if (found.empty() && collated)
        throw InputError(path + ": its processors are in the collated format (processorsN); shellmarch reads the uncollated "
                         "processorN directories: decompose with -fileHandler uncollated, or give --case reconstructed");
    std::vector<std::string> dirs;
    for (auto& [n, dir] : found) {
        if (n != long(dirs.size()))
            throw InputError(path + ": processor" + std::to_string(dirs.size()) + " is missing (the case has processor" +
                             std::to_string(n) + "): a decomposition copied in part");
        dirs.push_back(dir.string());
    }
    long asked = foam_subdomains(root);
    if (!dirs.empty() && asked >= 0 && asked != long(dirs.size()))
        throw InputError(path + ": system/decomposeParDict asks for " + std::to_string(asked) + " subdomains but the case has " +
                         std::to_string(dirs.size()) + " processor directories: processor" + std::to_string(dirs.size()) +
                         (asked > long(dirs.size()) ? " is missing" : " and beyond are left from another decomposition"));
    return dirs;
}

std::string times_text(const std::vector<double>& times) {
    std::string text;
    for (size_t i = 0; i < times.size() && i < 8; ++i) {
        char t[32];
        std::snprintf(t, sizeof t, "%s%g", i ? " " : "", times[i]);
        text += t;
    }
    return times.size() > 8 ? text + " ... (" + std::to_string(times.size()) + " in all)" : text;
}

Series open_foam(const std::string& path, FoamCase foam_case) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": no such file or directory");
    const fs::path root = foam_root(path);
    const bool reconstructed = fs::is_directory(root / "constant" / "polyMesh", ec);
    Series series{path, Format::OpenFoam, {}, {}, {}};
    if (foam_case == FoamCase::Decomposed) series.case_dirs = foam_processors(path, root);
    if (series.case_dirs.empty()) {
        if (!reconstructed)
            throw InputError(path + ": " + root.string() + (foam_case == FoamCase::Reconstructed && fs::is_directory(root / "processor0", ec)
                                                                ? " has no constant/polyMesh: the case is decomposed only (run "
                                                                  "reconstructPar, or leave out --case reconstructed)"
                                                                : " is not an OpenFOAM case: it has neither constant/polyMesh nor processor directories"));
        series.case_dirs.push_back(root.string());
    }
    for (size_t i = 0; i < series.case_dirs.size(); ++i) {
        const std::string name = path + (series.case_dirs.size() > 1 ? " " + fs::path(series.case_dirs[i]).filename().string() : "");
        std::vector<double> times = reader_times(foam_reader(series.case_dirs[i], name));
        if (i == 0) series.times = times;
        else if (times != series.times)
            throw InputError(name + " has the times " + times_text(times) + " but " + fs::path(series.case_dirs[0]).filename().string() +
                             " has " + times_text(series.times) + ": the processors' time directories differ (a run or "
                             "decomposePar stopped part way)");
    }
    return series;
}

// The internal mesh of each wanted case directory at the step's time, its point fields only
// (the cell fields' point averages among them).
void read_foam(const Series& series, size_t step, Progress& progress, const std::vector<bool>& wanted, const PieceVisitor& visit) {
    for (size_t i = 0; i < series.case_dirs.size(); ++i) {
        const std::string dir = fs::path(series.case_dirs[i]).filename().string();
        const std::string name = fs::path(series.path).filename().string() + (series.case_dirs.size() > 1 ? " " + dir : "");
        Piece piece{name, nullptr};
        if (wanted.empty() || (i < wanted.size() && wanted[i])) {
            progress.stage("reading " + name);
            const std::string where = series.path + (series.case_dirs.size() > 1 ? " " + dir : "");
            vtkSmartPointer<vtkOpenFOAMReader> reader = foam_reader(series.case_dirs[i], where);
            observe(reader, progress);
            begin_read();
            reader->UpdateTimeStep(series.times.at(step));
            end_read(where);
            auto* tree = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
            vtkUnstructuredGrid* mesh = nullptr;
            if (tree) add_leaves(tree, name, [&](const std::string&, vtkUnstructuredGrid* grid) { mesh = mesh ? mesh : grid; });
            if (!mesh) throw InputError(where + ": the OpenFOAM reader found no internal mesh");
            piece.grid = keep(mesh);
            piece.grid->GetCellData()->Initialize();
            progress.done();
        }
        visit(i, piece);
    }
}
}  // namespace

Series open_series(const std::string& path, FoamCase foam_case) {
    Format format = format_of(path);
    if (format == Format::OpenFoam) return open_foam(path, foam_case);
    check_file(path);
    if (format == Format::Pvd) return open_pvd(path);
    if (format == Format::Exodus) {
        check_netcdf_size(path);
        return {path, format, listed_times<vtkExodusIIReader>(path, &vtkExodusIIReader::SetFileName), {}};
    }
    if (format == Format::EnSight) {
        check_claimed_sizes(path, format);
        return {path, format, listed_times<vtkGenericEnSightReader>(path, &vtkGenericEnSightReader::SetCaseFileName), {}};
    }
    if (format == Format::Cgns) return open_cgns(path);
    if (format == Format::Fluent) {
        if (!fs::is_regular_file(fluent_data(path)))
            Progress::warn(path + ": no " + fs::path(fluent_data(path)).filename().string() + " beside it: the mesh alone, with no fields");
    }
    return {path, format, {0.0}, {}};
}

void visit_step(const Series& series, size_t step, Progress& progress, const std::vector<bool>& wanted,
                const PieceVisitor& visit) {
    // Not "internal error": the file's claims outgrew this machine's memory.
    try {
        if (series.format == Format::OpenFoam) {
            read_foam(series, step, progress, wanted, visit);
            return;
        }
        if (series.format != Format::Pvd) {
            read_file(series.path, series.format, step, progress, wanted, 0, visit);
            return;
        }
        size_t pieces = 0;
        for (const std::string& file : series.files[step]) pieces += read_file(file, format_of(file), 0, progress, wanted, pieces, visit);
    } catch (const std::bad_alloc&) {
        throw InputError(series.path + ": ran out of memory reading timestep " + std::to_string(step) +
                         "; it holds more than this machine has room for");
    }
}

std::vector<Piece> read_step(const Series& series, size_t step, Progress& progress, const std::vector<bool>& wanted) {
    std::vector<Piece> pieces;
    visit_step(series, step, progress, wanted, [&](size_t, Piece& p) { pieces.push_back(std::move(p)); });
    return pieces;
}

}  // namespace sm
