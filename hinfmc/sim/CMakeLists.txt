# sim/: the Simbody arm, the plants and the estimators (single trials, and batches of trials
# in SIMD lanes). Knows nothing of campaigns.
add_library(hinfmc_sim STATIC
  arm.cpp
  arm_closed_form.cpp
  batch.cpp
  deterministic_math.cpp
  estimators.cpp
  lane_by_lane.cpp
  plants.cpp
  prediction.cpp
)
hinfmc_library(hinfmc_sim sim PRIVATE_HEADERS lanes.hpp)
target_link_libraries(hinfmc_sim PUBLIC Eigen3::Eigen)
hinfmc_uses_simbody(hinfmc_sim)

# The batch kernels (sim/batch.hpp) run 4 trials per AVX register when the build machine has
# AVX (HINFMC_SIMD=auto), else in SSE2 pairs. Their results are the same bits either way
# (SLEEF's cinz functions, no FMA contraction), so the choice changes speed only. Only
# batch.cpp gets the flag: it alone handles the lane vector type (sim/lanes.hpp).
set(HINFMC_SIMD "auto" CACHE STRING "Instruction set of the batch kernels: auto, avx or sse2")
set_property(CACHE HINFMC_SIMD PROPERTY STRINGS auto avx sse2)
set(simd ${HINFMC_SIMD})
if(simd STREQUAL "auto")
  include(CheckCXXSourceRuns)
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx\") ? 0 : 1; }"
                        HINFMC_HOST_HAS_AVX)
  if(HINFMC_HOST_HAS_AVX)
    set(simd avx)
  else()
    set(simd sse2)
  endif()
endif()
message(STATUS "hinfmc: batch kernels use ${simd}")
set(batch_flags -ffp-contract=off -Wno-psabi)
if(simd STREQUAL "avx")
  list(APPEND batch_flags -mavx)
endif()
set_source_files_properties(batch.cpp PROPERTIES COMPILE_OPTIONS "${batch_flags}")
# The adaptive EKF's and the IMM's batch kernels are their reference classes, one per lane
# (lane_by_lane.cpp): no fused multiply-adds there either, whatever flags a build adds.
set_source_files_properties(estimators.cpp prediction.cpp lane_by_lane.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# Eigen aligns its fixed-size types to 32 bytes under -mavx and to 16 without: batch.cpp
# must see the same layout as every file it shares State, NlpvModel, ... with, whatever
# flags those get (a global -march=native included). So every user of hinfmc::sim, the
# installed package's consumers among them, gets 16 bytes. batch.cpp instantiates no Eigen
# reduction, so no Eigen arithmetic differs between it and the rest.
target_compile_definitions(hinfmc_sim PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)
# SLEEF (Debian libsleef-dev) has no CMake package: linked by name, which the installed
# package's consumers resolve the same way (cmake/hinfmcConfig.cmake.in checks for it).
find_library(SLEEF_LIBRARY sleef REQUIRED)
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
target_include_directories(hinfmc_sim SYSTEM PRIVATE ${SLEEF_INCLUDE_DIR})
target_link_libraries(hinfmc_sim PRIVATE sleef)
