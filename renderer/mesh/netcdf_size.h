// Exodus II files in netCDF's classic formats read past their end as zeros, without an error.
// This check compares the file's size with where its header says the data end.
#pragma once

#include <string>

namespace sm {

// Throws InputError when a classic-format netCDF file is shorter than its header says; files in
// other formats (HDF5-based netCDF-4 checks itself) pass untouched.
void check_netcdf_size(const std::string& path);

}  // namespace sm
