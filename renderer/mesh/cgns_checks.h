// A CGNS file's tree walked before VTK's vtkCGNSReader reads it. VTK 9.1's reader trusts every
// node it reads: a count too short is read past (its own buffers), a node it cannot read ends the
// process (cgio_error_exit), a section that does not tile the cells writes past them. The walk
// reads the same nodes through the same library (VTK's own cgio, over HDF5) and refuses, naming
// the file and the node, whatever the reader would not survive or would read wrongly.
#pragma once

#include <string>
#include <vector>

namespace sm {

struct CgnsLayout {
    std::vector<std::string> surface_bases;  // bases of cell dimension below 3: not read
    size_t zones = 0;                        // in the bases that are read
    std::vector<double> times;               // theirs, one per step; {0} where they list none
};

// Throws InputError naming the file, the node and the problem.
CgnsLayout check_cgns(const std::string& path);

}  // namespace sm
