# statistics/: descriptive statistics, confidence intervals and paired tests (Boost.Math
# distributions). Knows nothing of campaigns; the lowest library of the results side.
add_library(hinfmc_statistics statistics.cpp)
target_include_directories(hinfmc_statistics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hinfmc_statistics PRIVATE Boost::headers)
