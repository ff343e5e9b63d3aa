add_executable(study_tests cli_bad_input_test.cpp cli_campaign_test.cpp cli_fault_test.cpp cli_linearize_test.cpp cli_regress_test.cpp cli_trial_test.cpp config_test.cpp engine_test.cpp metrics_test.cpp
  fair_comparison_test.cpp meaningful_study_test.cpp random_stream_test.cpp sweep_test.cpp trial_test.cpp
  worst_case_test.cpp)
target_link_libraries(study_tests PRIVATE hinfmc_study GTest::gtest_main)
target_compile_definitions(study_tests PRIVATE
  HINFMC_EXECUTABLE="$<TARGET_FILE:hinfmc>"
  HINFMC_TESTS_WITH_MPI=$<BOOL:${MPI_CXX_FOUND}>
  HINFMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(study_tests hinfmc)
gtest_discover_tests(study_tests DISCOVERY_TIMEOUT 60)
