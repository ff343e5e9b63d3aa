# base/: what every layer above it may throw or write — the typed errors the CLI maps to exit
# codes, atomic output files and the path rules, name tables, the directory layout.
add_library(hinfmc_base STATIC output.cpp)
hinfmc_library(hinfmc_base base)
target_link_libraries(hinfmc_base PUBLIC hinfmc_vocabulary Eigen3::Eigen)
