add_executable(study_tests cli_bad_input_test.cpp cli_campaign_test.cpp cli_fault_test.cpp cli_linearize_test.cpp cli_regress_test.cpp cli_trial_test.cpp config_test.cpp engine_test.cpp metrics_test.cpp
  fair_comparison_test.cpp meaningful_study_test.cpp random_stream_test.cpp sweep_test.cpp trial_batch_test.cpp trial_test.cpp
  worst_case_test.cpp multibody_accuracy_test.cpp cli_hostile_names_test.cpp)
target_link_libraries(study_tests PRIVATE hinfmc_study SQLite::SQLite3 GTest::gtest_main)
target_compile_definitions(study_tests PRIVATE
  HINFMC_EXECUTABLE="$<TARGET_FILE:hinfmc>"
  HINFMC_TESTS_WITH_MPI=$<BOOL:${MPI_CXX_FOUND}>
  HINFMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(study_tests hinfmc)
gtest_discover_tests(study_tests DISCOVERY_TIMEOUT 60)
# Peak memory at the documented limits: 10^8 trials (stopped by SIGINT) and its resume
# stay within 50 MB of a 1000-trial run.
add_test(NAME study.memory_at_the_stated_limits
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/memory_at_limits.py $<TARGET_FILE:hinfmc> 8)
set_tests_properties(study.memory_at_the_stated_limits PROPERTIES TIMEOUT 300)
