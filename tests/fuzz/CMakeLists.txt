# Built only with -DHINFMC_FUZZ=ON and clang (libFuzzer); see README.md.
add_executable(config_fuzz config_fuzz.cpp)
target_link_libraries(config_fuzz PRIVATE hinfmc_study)
target_link_options(config_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(baseline_fuzz baseline_fuzz.cpp)
target_link_libraries(baseline_fuzz PRIVATE hinfmc_study)
target_compile_definitions(baseline_fuzz PRIVATE
  HINFMC_REFERENCE_BASELINE="${PROJECT_SOURCE_DIR}/tests/baselines/multibody.baseline.json")
target_link_options(baseline_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(gnuplot_fuzz gnuplot_fuzz.cpp)
target_link_libraries(gnuplot_fuzz PRIVATE hinfmc_reports)
target_link_options(gnuplot_fuzz PRIVATE -fsanitize=fuzzer)
