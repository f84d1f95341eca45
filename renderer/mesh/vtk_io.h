// VTK readers behind one interface: a file is a series of timesteps, each a list of pieces.
#pragma once

#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include <functional>
#include <string>
#include <vector>

namespace sm {

class Progress;

enum class Format { Vtu, LegacyVtk, Pvtu, Vtm, Pvd, Exodus, EnSight, OpenFoam, Cgns, Fluent };

// How an OpenFOAM case is read: each processor directory a piece where decomposePar left them
// (the root's mesh where it left none), or the root's reconstructed mesh and times.
enum class FoamCase { Decomposed, Reconstructed };

struct Series {
    std::string path;
    Format format;
    std::vector<double> times;                     // one per timestep
    std::vector<std::vector<std::string>> files;   // .pvd: the files of each timestep
    std::vector<std::string> case_dirs;            // OpenFOAM: the directories read as pieces, in order
};

// Checks that the file exists, is not empty and has a format we read; lists its timesteps. An
// OpenFOAM case is checked whole here: its processors numbered from 0 with none missing, and
// the same times in each.
Series open_series(const std::string& path, FoamCase foam_case = FoamCase::Decomposed);

struct Piece {
    std::string name;  // file, piece or block, for messages
    vtkSmartPointer<vtkUnstructuredGrid> grid;  // null for a piece that was not wanted
};

// Every piece of one timestep, or, with wanted (one flag per piece), only those it flags: the
// others keep their place with a null grid. Throws InputError with VTK's message when a reader fails.
std::vector<Piece> read_step(const Series& series, size_t step, Progress& progress, const std::vector<bool>& wanted = {});

// The same pieces one at a time, each handed to visit (with its number) as soon as it is read;
// what visit does not keep is gone before the next piece is read.
using PieceVisitor = std::function<void(size_t index, Piece& piece)>;
void visit_step(const Series& series, size_t step, Progress& progress, const std::vector<bool>& wanted,
                const PieceVisitor& visit);

}  // namespace sm
