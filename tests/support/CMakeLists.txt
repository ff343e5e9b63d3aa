# hinfmc_test_support: what the synthesis tests and the benchmark share — seeded LMI
# instances (instances.hpp) and CSDP as the independent reference solver (csdp_reference.hpp).
# Header-only; included as "tests/support/<header>". Added by the top-level CMakeLists.txt
# when tests or benchmarks are built (the benchmark does not need BUILD_TESTING).
add_library(hinfmc_test_support INTERFACE)
target_include_directories(hinfmc_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(hinfmc_test_support INTERFACE hinfmc_synthesis hinfmc_csdp Eigen3::Eigen)
