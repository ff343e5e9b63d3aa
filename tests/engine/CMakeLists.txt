hinfmc_test(engine_tests LIBRARY hinfmc_engine SOURCES engine_test.cpp)
