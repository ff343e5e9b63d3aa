# Built only with -DHINFMC_FUZZ=ON and clang (libFuzzer); see README.md.
add_executable(config_fuzz config_fuzz.cpp)
target_link_libraries(config_fuzz PRIVATE hinfmc_study)
target_link_options(config_fuzz PRIVATE -fsanitize=fuzzer)
