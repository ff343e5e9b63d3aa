cmake_minimum_required(VERSION 3.18)
project(hinfmc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HINFMC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HINFMC_BUILD_BENCHMARKS "Build the Google Benchmark executable" ON)
option(HINFMC_WITH_MPI "Use OpenMPI when it is found" ON)
option(HINFMC_FUZZ "Build the libFuzzer target for the configuration parser (clang only)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(HINFMC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HINFMC_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HINFMC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- Dependencies: Debian packages only, installed by scripts/install-deps ---------------
find_package(PkgConfig REQUIRED)
find_package(Simbody REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)
# CSDP (libsdp-dev) is an independent SDP solver used only by tests and benchmarks to
# cross-check the Ipopt LMI solutions.
find_library(CSDP_LIBRARY sdp REQUIRED)
find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
find_package(LAPACK REQUIRED)
add_library(hinfmc_csdp INTERFACE)
target_include_directories(hinfmc_csdp SYSTEM INTERFACE ${CSDP_INCLUDE_DIR}/csdp)
# No define: CSDP 6.2 headers use int indices unconditionally (NOSHORTS is obsolete) and Debian built libsdp without BIT64.
target_link_libraries(hinfmc_csdp INTERFACE ${CSDP_LIBRARY} ${LAPACK_LIBRARIES} m)
if(HINFMC_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# Simbody's Debian build keeps debug-only members in its classes: every translation unit
# that includes Simbody headers must be compiled without NDEBUG (DESIGN.md §4). Only the
# targets that include Simbody get this, so Eigen keeps its fast paths elsewhere.
function(hinfmc_uses_simbody target)
  target_compile_options(${target} PRIVATE -UNDEBUG)
  target_link_libraries(${target} PRIVATE ${Simbody_LIBRARIES})
  target_include_directories(${target} SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
endfunction()

# Layers, lowest first: statistics → vocabulary → {reports, study}; sim, synthesis → study;
# study, reports → cli (the executable). README.md ("Layout") draws the picture.
add_subdirectory(statistics)
add_subdirectory(vocabulary)
add_subdirectory(sim)
add_subdirectory(synthesis)
add_subdirectory(reports)
add_subdirectory(study)
add_subdirectory(cli)

if(HINFMC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(HINFMC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
