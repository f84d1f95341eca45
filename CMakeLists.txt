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
# libFuzzer targets (tests/fuzz/), built by clang: every library gets the fuzzer's coverage and
# ASan + UBSan; the targets are the only ones that link the fuzzer itself.
option(SHELLMARCH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(SHELLMARCH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Vulkan structs are written Type t{VK_STRUCTURE_TYPE_...} and zero the rest on purpose.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel FiltersCore IOCore IOLegacy IOXML IOXMLParser IOExodus IOEnSight IOGeometry IOCGNSReader cgns)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_package(Vulkan REQUIRED)
find_package(PkgConfig REQUIRED)

# Shaders become headers of SPIR-V words (sm_NAME_spv) at build time, from shaders/SOURCE (the
# extension names the stage) with the -D definitions that follow; the depfile lists the shared headers each one includes, so
# only what changed is rebuilt.
set(SHADER_OUT ${CMAKE_BINARY_DIR}/generated)
function(shellmarch_shader name source)
  set(src ${CMAKE_SOURCE_DIR}/shaders/${source})
  set(out ${SHADER_OUT}/shaders/${name}.spv.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SHADER_OUT}/shaders
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${CMAKE_SOURCE_DIR}/shaders ${ARGN} --vn sm_${name}_spv
            --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src} DEPFILE ${out}.d
    COMMENT "glslangValidator ${source}")
  set_property(GLOBAL APPEND PROPERTY SHELLMARCH_SHADERS ${out})
endfunction()
shellmarch_shader(march march.comp)
shellmarch_shader(march_compute march.comp -DSM_TRAVERSAL_COMPUTE)
# Lit frames (--shading): the marcher with the gradient probes, with ray queries or the compute traversal.
shellmarch_shader(march_lit march.comp -DSM_LIGHTING=1)
shellmarch_shader(march_compute_lit march.comp -DSM_TRAVERSAL_COMPUTE -DSM_LIGHTING=1)
shellmarch_shader(point_query point_query.comp)
# The pipeline traversal: the marcher as a ray-generation shader, and its hit and miss shaders.
shellmarch_shader(march_rgen march.rgen)
shellmarch_shader(shell_hit_rchit shell_hit.rchit)
shellmarch_shader(shell_hit_rahit shell_hit.rahit)
shellmarch_shader(shell_hit_rmiss shell_hit.rmiss)
shellmarch_shader(scan scan.comp)
shellmarch_shader(compact compact.comp)
shellmarch_shader(composite composite.comp)
# For bench/march_profile.cpp only: the marcher counting its element steps, and its queries alone.
shellmarch_shader(march_counting march.comp -DSM_COUNT_STEPS)
shellmarch_shader(queries queries.comp)
shellmarch_shader(march_counting_compute march.comp -DSM_COUNT_STEPS -DSM_TRAVERSAL_COMPUTE)
shellmarch_shader(queries_compute queries.comp -DSM_TRAVERSAL_COMPUTE)
get_property(shader_headers GLOBAL PROPERTY SHELLMARCH_SHADERS)

# Everything one rank does to turn its clusters into fragments: no MPI, no window.
add_library(shellmarch_renderer STATIC
  ${shader_headers}
  renderer/frame.cpp
  renderer/rank_renderer.cpp
  renderer/bvh.cpp
  renderer/hull.cpp
  core/text_file.cpp
  renderer/transfer_function.cpp
  renderer/reference/cpu_marcher.cpp
  renderer/vk/accel.cpp
  renderer/vk/buffer.cpp
  renderer/vk/compute.cpp
  renderer/vk/context.cpp
  renderer/vk/device_choice.cpp
  renderer/vk/gpu_marcher.cpp
  renderer/vk/lists.cpp
  renderer/mesh/cells.cpp
  renderer/mesh/cgns_checks.cpp
  renderer/mesh/dataset.cpp
  renderer/mesh/file_checks.cpp
  renderer/mesh/netcdf_size.cpp
  renderer/mesh/partition.cpp
  renderer/mesh/progress.cpp
  renderer/mesh/quadratic.cpp
  renderer/mesh/derived_points.cpp
  renderer/mesh/topology.cpp
  renderer/mesh/vtk_io.cpp)
target_include_directories(shellmarch_renderer PUBLIC ${CMAKE_SOURCE_DIR} ${GLM_INCLUDE_DIR}
  PRIVATE ${METIS_INCLUDE_DIR} ${SHADER_OUT})
target_link_libraries(shellmarch_renderer PUBLIC ${VTK_LIBRARIES} Vulkan::Vulkan Threads::Threads
  PRIVATE ${METIS_LIBRARY} nlohmann_json::nlohmann_json)

# The only library that moves data with MPI.
add_library(shellmarch_mpi STATIC mpi/assignment.cpp mpi/compositor.cpp mpi/exchange.cpp)
target_include_directories(shellmarch_mpi PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(shellmarch_mpi PUBLIC shellmarch_renderer MPI::MPI_CXX)

# The commands but main.cpp and the window, for the binary, the tests and the fuzzers.
add_library(shellmarch_app STATIC app/camera.cpp app/image_io.cpp app/info.cpp app/options.cpp app/output_files.cpp
  app/render.cpp app/session.cpp app/session_file.cpp app/stats.cpp app/view/random_script.cpp app/view/script.cpp)
target_link_libraries(shellmarch_app PUBLIC shellmarch_renderer shellmarch_mpi nlohmann_json::nlohmann_json)

# The viewer's window and panel: Debian's libimgui.a holds its GLFW and Vulkan backends.
pkg_check_modules(VIEWER REQUIRED IMPORTED_TARGET glfw3 imgui)
add_library(shellmarch_viewer STATIC app/view/tf_editor.cpp app/view/viewer.cpp app/view/window.cpp)
target_link_libraries(shellmarch_viewer PUBLIC shellmarch_app PkgConfig::VIEWER)

add_executable(shellmarch app/main.cpp)
target_link_libraries(shellmarch PRIVATE shellmarch_viewer CLI11::CLI11)

enable_testing()
add_subdirectory(tests)

# Benchmarks, run by hand (bench/): the compositor's device passes against their CPU twins, and
# where a frame's time goes (the ray-query floor, the cost per element step).
add_executable(bench_list_passes bench/list_passes.cpp)
target_link_libraries(bench_list_passes PRIVATE shellmarch_renderer shellmarch_mpi)
add_executable(bench_oracle_image bench/oracle_image.cpp)
target_link_libraries(bench_oracle_image PRIVATE shellmarch_vtk_oracle nlohmann_json::nlohmann_json)
# gpu-check.sh's comparisons and medians, shipped in the bundle (scripts/bundle.sh): the standard
# library and nlohmann-json only, for GPU nodes without python.
add_executable(gpu_check_tool bench/gpu_check_tool.cpp)
target_link_libraries(gpu_check_tool PRIVATE nlohmann_json::nlohmann_json)
add_executable(bench_march_profile bench/march_profile.cpp)
target_include_directories(bench_march_profile PRIVATE ${SHADER_OUT})
target_link_libraries(bench_march_profile PRIVATE shellmarch_renderer)
# bench/soak.sh's random viewer scripts.
add_executable(bench_soak_script bench/soak_script.cpp)
target_link_libraries(bench_soak_script PRIVATE shellmarch_app)

if(SHELLMARCH_FUZZ)
  add_executable(fuzz_mesh tests/fuzz/fuzz_mesh.cpp)
  target_link_libraries(fuzz_mesh PRIVATE shellmarch_renderer)
  target_compile_definitions(fuzz_mesh PRIVATE SHELLMARCH_FUZZ_CASES="${CMAKE_SOURCE_DIR}/tests/fuzz")
  add_executable(fuzz_transfer_function tests/fuzz/fuzz_transfer_function.cpp)
  target_link_libraries(fuzz_transfer_function PRIVATE shellmarch_renderer nlohmann_json::nlohmann_json)
  add_executable(fuzz_session tests/fuzz/fuzz_session.cpp)
  target_link_libraries(fuzz_session PRIVATE shellmarch_app)
  # The viewer's scripted actions through the pure functions its run_script calls (the opacity
  # and preset edits are the editor's, whose file links ImGui).
  add_executable(fuzz_view_actions tests/fuzz/fuzz_view_actions.cpp)
  target_link_libraries(fuzz_view_actions PRIVATE shellmarch_viewer)
  foreach(target fuzz_mesh fuzz_transfer_function fuzz_session fuzz_view_actions)
    target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
