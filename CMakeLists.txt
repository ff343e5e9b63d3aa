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
option(HINFMC_WERROR "Treat compiler warnings in hinfmc's own targets as errors (-Werror)" OFF)

# The warnings of hinfmc's own code. Every target of this project links hinfmc_warnings
# PRIVATE through $<BUILD_INTERFACE:...> (hinfmc_link_warnings() at the end of this file),
# so the flags reach neither third-party code nor the installed package's consumers.
add_library(hinfmc_warnings INTERFACE)
target_compile_options(hinfmc_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wmissing-declarations $<$<BOOL:${HINFMC_WERROR}>:-Werror>)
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
find_package(tomlplusplus REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
# The worst-case search (study/worst_case.hpp): Debian libnlopt-cxx-dev.
find_package(NLopt REQUIRED CONFIG PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx
             NO_DEFAULT_PATH)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)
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

# hinfmc_library(<target> <name> [PRIVATE_HEADERS <file>...]): makes <target>, a library
# of the folder hinfmc/<name>/, part of the installed package: the alias hinfmc::<name> (the
# name a consumer of the installed package links, EXPORT_NAME), the include path (the source
# root in the build tree, so "hinfmc/sim/arm.hpp"; <prefix>/include once installed, so
# <hinfmc/sim/arm.hpp> the same way), C++17 for every includer, and install rules for the
# library and the folder's *.hpp (into include/hinfmc/<name>/; PRIVATE_HEADERS, headers only
# the folder's own .cpp files include, stay out). Dependencies are the caller's: PUBLIC only
# what the installed headers include.
function(hinfmc_library target name)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "PRIVATE_HEADERS")
  add_library(hinfmc::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:include>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  install(TARGETS ${target} EXPORT hinfmcTargets ARCHIVE DESTINATION lib)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  foreach(header IN LISTS arg_PRIVATE_HEADERS)
    list(REMOVE_ITEM headers ${CMAKE_CURRENT_SOURCE_DIR}/${header})
  endforeach()
  install(FILES ${headers} DESTINATION include/hinfmc/${name})
endfunction()

# Layers, lowest first (a folder includes only its own and lower layers; scripts/check-layers
# keeps it so in ctest, with no include cycle between components):
#   statistics → vocabulary, sim, synthesis → base → estimators, reports → config → model →
#   engine → store → study → cli (the executable). README.md ("Where things live") says each folder's job.
foreach(layer statistics vocabulary sim synthesis base estimators config reports model engine store study cli)
  add_subdirectory(hinfmc/${layer})
endforeach()

if(HINFMC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING OR HINFMC_BUILD_BENCHMARKS)
  # CSDP (libsdp-dev) is an independent SDP solver used only by tests and benchmarks to
  # cross-check the Ipopt LMI solutions; the library and the installed package never need it.
  find_library(CSDP_LIBRARY sdp REQUIRED)
  find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
  find_package(LAPACK REQUIRED)
  add_library(hinfmc_csdp INTERFACE)
  target_include_directories(hinfmc_csdp SYSTEM INTERFACE ${CSDP_INCLUDE_DIR}/csdp)
  # No define: CSDP 6.2 headers use int indices unconditionally (NOSHORTS is obsolete) and Debian built libsdp without BIT64.
  target_link_libraries(hinfmc_csdp INTERFACE ${CSDP_LIBRARY} ${LAPACK_LIBRARIES} m)
  # hinfmc_test_support: the LMI instances and the CSDP reference of the tests and the benchmark.
  add_subdirectory(tests/support)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(HINFMC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# --- The installed package: find_package(hinfmc) gives hinfmc::<library> and hinfmc::hinfmc
# (the executable); tests/package/ checks it from a separate project. ---------------------
include(CMakePackageConfigHelpers)
# The static libraries' PRIVATE dependencies are link dependencies of whoever links them, so
# hinfmcConfig.cmake finds them again; MPI only when this build used it.
if(MPI_CXX_FOUND)
  set(HINFMC_PACKAGE_USES_MPI ON)
else()
  set(HINFMC_PACKAGE_USES_MPI OFF)
endif()
install(EXPORT hinfmcTargets NAMESPACE hinfmc:: DESTINATION lib/cmake/hinfmc)
configure_package_config_file(cmake/hinfmcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hinfmcConfig.cmake INSTALL_DESTINATION lib/cmake/hinfmc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hinfmcConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hinfmcConfig.cmake ${PROJECT_BINARY_DIR}/hinfmcConfigVersion.cmake
        DESTINATION lib/cmake/hinfmc)

# Every compiled target of this project, in every folder, gets hinfmc_warnings (see above).
function(hinfmc_link_warnings directory)
  get_property(targets DIRECTORY ${directory} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
      target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:hinfmc_warnings>)
    endif()
  endforeach()
  get_property(subdirectories DIRECTORY ${directory} PROPERTY SUBDIRECTORIES)
  foreach(subdirectory IN LISTS subdirectories)
    hinfmc_link_warnings(${subdirectory})
  endforeach()
endfunction()
hinfmc_link_warnings(${PROJECT_SOURCE_DIR})
