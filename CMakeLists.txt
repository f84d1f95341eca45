cmake_minimum_required(VERSION 3.25)
project(shellmarch LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SHELLMARCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SHELLMARCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)

find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel FiltersCore IOCore IOLegacy IOXML IOXMLParser IOExodus)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# Everything one rank does to turn its clusters into fragments: no MPI, no window.
add_library(shellmarch_renderer STATIC
  renderer/mesh/cells.cpp
  renderer/mesh/dataset.cpp
  renderer/mesh/netcdf_size.cpp
  renderer/mesh/partition.cpp
  renderer/mesh/progress.cpp
  renderer/mesh/topology.cpp
  renderer/mesh/vtk_io.cpp)
target_include_directories(shellmarch_renderer PUBLIC ${CMAKE_SOURCE_DIR} ${GLM_INCLUDE_DIR}
  PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(shellmarch_renderer PUBLIC ${VTK_LIBRARIES} PRIVATE ${METIS_LIBRARY})

# The only library that moves data with MPI.
add_library(shellmarch_mpi STATIC mpi/assignment.cpp)
target_include_directories(shellmarch_mpi PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shellmarch_mpi PUBLIC shellmarch_renderer MPI::MPI_CXX)

add_executable(shellmarch app/main.cpp app/info.cpp)
target_link_libraries(shellmarch PRIVATE shellmarch_renderer shellmarch_mpi nlohmann_json::nlohmann_json CLI11::CLI11)

enable_testing()
add_subdirectory(tests)
