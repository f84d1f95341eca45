find_package(GTest REQUIRED)
include(GoogleTest)

set(SHELLMARCH_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "the shared real datasets")

# Unit tests run in both builds; app and mpi tests drive the shellmarch binary. Each links what it
# names after LINK, and GoogleTest and nlohmann-json: a test of the command line needs no VTK.
function(shellmarch_test name label)
  cmake_parse_arguments(PARSE_ARGV 2 T "" "" "LINK")
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LINK} GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    SHELLMARCH_SHARED_DATA="${SHELLMARCH_SHARED_DATA}"
    SHELLMARCH_DATA="${CMAKE_SOURCE_DIR}/data"
    SHELLMARCH_BINARY="$<TARGET_FILE:shellmarch>"
    SHELLMARCH_BUILD="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT 900 DISCOVERY_TIMEOUT 60)
endfunction()

shellmarch_test(test_elements unit unit/test_elements.cpp LINK shellmarch_renderer)
shellmarch_test(test_topology unit unit/test_topology.cpp unit/mesh_builder.cpp LINK shellmarch_renderer)
shellmarch_test(test_hull unit unit/test_hull.cpp unit/mesh_builder.cpp LINK shellmarch_renderer)
shellmarch_test(test_xor_real_meshes unit unit/test_xor_real_meshes.cpp LINK shellmarch_renderer)
shellmarch_test(test_partition unit unit/test_partition.cpp unit/mesh_builder.cpp LINK shellmarch_renderer)
shellmarch_test(test_assignment unit unit/test_assignment.cpp LINK shellmarch_mpi)
shellmarch_test(test_device_choice unit unit/test_device_choice.cpp LINK shellmarch_renderer)
shellmarch_test(test_readers unit unit/test_readers.cpp LINK shellmarch_renderer)
shellmarch_test(test_derived_points unit unit/test_derived_points.cpp LINK shellmarch_renderer)
shellmarch_test(test_transfer_function unit unit/test_transfer_function.cpp LINK shellmarch_renderer)
shellmarch_test(test_output_files unit unit/test_output_files.cpp LINK shellmarch_app)
shellmarch_test(test_view_logic unit unit/test_view_logic.cpp LINK shellmarch_app)
shellmarch_test(test_info_cli app app/test_info_cli.cpp LINK ${VTK_LIBRARIES})
add_dependencies(test_info_cli shellmarch)

# The shared headers must stay valid GLSL: compile a shader that uses them.
add_test(NAME shared_headers_compile_as_glsl
  COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${CMAKE_SOURCE_DIR} -o ${CMAKE_CURRENT_BINARY_DIR}/shared_headers.spv
          ${CMAKE_CURRENT_SOURCE_DIR}/unit/shared_headers.comp)
set_tests_properties(shared_headers_compile_as_glsl PROPERTIES LABELS unit)

# An independent image oracle for the marcher: VTK's own cell location and interpolation at the
# rendering contract's sample points. It shares no code with the renderer.
add_library(shellmarch_vtk_oracle STATIC oracle/vtk_oracle.cpp)
target_include_directories(shellmarch_vtk_oracle PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shellmarch_vtk_oracle PUBLIC ${VTK_LIBRARIES})
shellmarch_test(test_vtk_oracle unit oracle/test_vtk_oracle.cpp LINK shellmarch_vtk_oracle)
shellmarch_test(test_reference_marcher unit unit/test_reference_marcher.cpp unit/mesh_builder.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)
shellmarch_test(test_compositor unit unit/test_compositor.cpp LINK shellmarch_mpi shellmarch_vtk_oracle)

# The marcher on lavapipe with validation on, against the CPU reference and the VTK oracle.
shellmarch_test(test_marcher gpu gpu/test_marcher.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)

shellmarch_test(test_render_cli app app/test_render_cli.cpp LINK shellmarch_renderer)
add_dependencies(test_render_cli shellmarch)
target_compile_definitions(test_render_cli PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")

# Polyhedra and serendipity cells (issue 37): against the cells they are cut into, VTK's own
# decomposition of OpenFOAM's polyhedral flange (read with VTK's OpenFOAM reader) and the oracle.
shellmarch_test(test_polyhedra_cli app app/test_polyhedra_cli.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)
add_dependencies(test_polyhedra_cli shellmarch)
target_compile_definitions(test_polyhedra_cli PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")

# mpirun at 1 to 4 ranks against the one-process image, the VTK oracle, and failing ranks.
shellmarch_test(test_mpi_render mpi mpi/test_mpi_render.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)
target_compile_definitions(test_mpi_render PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(test_mpi_render shellmarch)

# The viewer under Xvfb with real input events, at 1 and 3 ranks.
shellmarch_test(test_viewer app app/test_viewer.cpp)
target_compile_definitions(test_viewer PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(test_viewer shellmarch)

# The compute traversal against ray queries, and its BVH search against every triangle in turn.
shellmarch_test(test_traversal gpu gpu/test_traversal.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)

shellmarch_test(test_lists gpu gpu/test_lists.cpp LINK shellmarch_mpi shellmarch_vtk_oracle)

# Cells wound either way, broken neighbour tables, quads shared by two pieces (issue 8).
shellmarch_test(test_winding gpu gpu/test_winding.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)

# vtkColorTransferFunction, the colour oracle of test_transfer_function, is in RenderingCore.
target_link_libraries(test_transfer_function PRIVATE VTK::RenderingCore)

# ParaView round trip: ParaView 5.11 imports colour maps shellmarch writes, and shellmarch reads
# those ParaView exports. Skipped (77) where bench/setup_paraview.sh has not been run.
add_executable(tf_tool paraview/tf_tool.cpp)
target_link_libraries(tf_tool PRIVATE shellmarch_renderer nlohmann_json::nlohmann_json)
add_test(NAME paraview_tf_roundtrip
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paraview/tf_roundtrip.sh $<TARGET_FILE:tf_tool>)
set_tests_properties(paraview_tf_roundtrip PROPERTIES LABELS paraview SKIP_RETURN_CODE 77 TIMEOUT 300)

# The portable bundle (issue 34): scripts/bundle.sh packs this build's shellmarch and
# gpu_check_tool; unpacked and run in a bare environment, it must render the flange as this build
# does and pass bin/gpu-check.sh --quick on lavapipe, from a tarball of at most 60 MiB.
add_test(NAME bundle_portable
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bundle/test_bundle.sh ${CMAKE_BINARY_DIR} ${SHELLMARCH_SHARED_DATA})
set_tests_properties(bundle_portable PROPERTIES LABELS bundle TIMEOUT 1800)

# The image `shellmarch render` writes, for every sampler, fragment mode and traversal: one rank's
# image path against its lists path and against three ranks.
shellmarch_test(test_image_paths mpi mpi/test_image_paths.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)
target_compile_definitions(test_image_paths PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(test_image_paths shellmarch)

# OpenFOAM cases (issue 37): the decomposed flange against the VTK oracle, at 1 and 3 ranks.
shellmarch_test(test_openfoam mpi mpi/test_openfoam.cpp LINK shellmarch_renderer shellmarch_vtk_oracle VTK::IOParallel VTK::ParallelCore)
target_compile_definitions(test_openfoam PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(test_openfoam shellmarch)

# Solvers' formats (issue 37). The CGNS files are written at test time by make_cgns with the CGNS
# library itself (Debian's libcgns-dev), not by VTK, which reads them.
find_path(CGNS_INCLUDE_DIR cgnslib.h REQUIRED)
find_library(CGNS_LIBRARY cgns REQUIRED)
add_executable(make_cgns cgns/make_cgns.cpp)
target_include_directories(make_cgns PRIVATE ${CGNS_INCLUDE_DIR})
target_link_libraries(make_cgns PRIVATE ${CGNS_LIBRARY})
shellmarch_test(test_solver_formats mpi mpi/test_solver_formats.cpp LINK shellmarch_renderer shellmarch_vtk_oracle)
target_compile_definitions(test_solver_formats PRIVATE SHELLMARCH_MPIEXEC="${MPIEXEC_EXECUTABLE}"
  SHELLMARCH_MAKE_CGNS="$<TARGET_FILE:make_cgns>")
add_dependencies(test_solver_formats shellmarch make_cgns)
