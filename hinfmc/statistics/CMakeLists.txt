# statistics/: descriptive statistics, confidence intervals and paired tests (Boost.Math
# distributions). Knows nothing of campaigns; the lowest library of the results side.
add_library(hinfmc_statistics STATIC statistics.cpp)
hinfmc_library(hinfmc_statistics statistics)
target_link_libraries(hinfmc_statistics PRIVATE Boost::headers)
