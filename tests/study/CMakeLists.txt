hinfmc_test(study_tests LIBRARY hinfmc_study SOURCES
  meaningful_study_test.cpp
  sweep_test.cpp
  worst_case_test.cpp)
