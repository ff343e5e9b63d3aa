# A project of its own that uses an installed hinfmc the way any consumer would: only
# find_package(hinfmc) and the exported targets (no C++ standard set here: the targets carry
# C++17). Configured, built and run by ../run_consumer.cmake (ctest: package.consumer).
cmake_minimum_required(VERSION 3.18)
project(hinfmc_consumer LANGUAGES CXX)

find_package(hinfmc REQUIRED)
# The test passes the prefix it installed to: make sure that is the hinfmc found.
if(DEFINED HINFMC_EXPECTED_DIR AND NOT hinfmc_DIR STREQUAL HINFMC_EXPECTED_DIR)
  message(FATAL_ERROR "found hinfmc in ${hinfmc_DIR}, expected ${HINFMC_EXPECTED_DIR}")
endif()

add_executable(hinfmc_consumer main.cpp)
target_link_libraries(hinfmc_consumer PRIVATE hinfmc::study hinfmc::reports)
target_compile_options(hinfmc_consumer PRIVATE -Wall -Wextra)
target_compile_definitions(hinfmc_consumer PRIVATE HINFMC_PACKAGE_VERSION="${hinfmc_VERSION}")
