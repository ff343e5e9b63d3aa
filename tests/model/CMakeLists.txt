hinfmc_test(model_tests LIBRARY hinfmc_model SOURCES
  fair_comparison_test.cpp
  metric_accumulator_test.cpp
  multibody_accuracy_test.cpp
  random_stream_test.cpp
  robust_filters_test.cpp
  trial_batch_test.cpp
  trial_test.cpp)
