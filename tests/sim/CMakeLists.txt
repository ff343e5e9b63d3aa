add_executable(sim_tests arm_test.cpp batch_test.cpp estimators_test.cpp kalman_filters_test.cpp
                         prediction_test.cpp)
target_link_libraries(sim_tests PRIVATE hinfmc_sim GTest::gtest_main OpenMP::OpenMP_CXX)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)
