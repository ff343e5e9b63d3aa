# base/: what every layer above it may throw, write or read — the typed errors the CLI maps
# to exit codes, atomic output files and the path rules, name tables, the directory layout,
# and the strict TOML table reader of the configuration.
add_library(hinfmc_base STATIC output.cpp toml_reader.cpp)
# toml_reader.hpp includes toml++, a PRIVATE dependency: it stays out of the installed headers.
hinfmc_library(hinfmc_base base PRIVATE_HEADERS toml_reader.hpp)
target_link_libraries(hinfmc_base PUBLIC hinfmc_vocabulary Eigen3::Eigen
  PRIVATE tomlplusplus::tomlplusplus)
