find_package(GTest REQUIRED)
include(GoogleTest)

# hinfmc_test(<name> LIBRARY <library> SOURCES <file>...): one GoogleTest executable per
# folder, testing the library of the same name. Every suite may run the real executable
# (tests/support/cli_runner.hpp) and read the source tree's examples and baselines.
function(hinfmc_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LIBRARY" "SOURCES")
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_LIBRARY} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HINFMC_EXECUTABLE="$<TARGET_FILE:hinfmc>"
    HINFMC_TESTS_WITH_MPI=$<BOOL:${MPI_CXX_FOUND}>
    HINFMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} hinfmc)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# One test folder per layer, mirroring hinfmc/.
foreach(layer statistics sim synthesis estimators config model engine store study reports cli)
  add_subdirectory(${layer})
endforeach()
# The installed package, used from a separate project (find_package(hinfmc)).
add_subdirectory(package)

# The physical design: no include cycle between components, no include against the layer
# order of hinfmc/ (scripts/check-layers).
add_test(NAME layers.no_cycle_no_back_edge
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check-layers ${PROJECT_SOURCE_DIR})
