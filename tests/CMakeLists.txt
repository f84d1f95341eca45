find_package(GTest REQUIRED)
include(GoogleTest)

set(SHELLMARCH_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "the shared real datasets")

function(shellmarch_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE shellmarch_renderer shellmarch_mpi GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    SHELLMARCH_SHARED_DATA="${SHELLMARCH_SHARED_DATA}"
    SHELLMARCH_DATA="${CMAKE_SOURCE_DIR}/data"
    SHELLMARCH_BINARY="$<TARGET_FILE:shellmarch>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

shellmarch_test(test_elements unit unit/test_elements.cpp)
