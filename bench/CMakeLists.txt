find_package(benchmark REQUIRED)
# One benchmark executable (not part of ctest); each layer adds its own *_bench.cpp here.
file(GLOB HINFMC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
add_executable(hinfmc_bench ${HINFMC_BENCH_SOURCES})
target_link_libraries(hinfmc_bench PRIVATE hinfmc_study hinfmc_sim hinfmc_test_support
                                           benchmark::benchmark_main)
if(TARGET hinfmc_synthesis)
  target_link_libraries(hinfmc_bench PRIVATE hinfmc_synthesis)
endif()
hinfmc_uses_simbody(hinfmc_bench)
