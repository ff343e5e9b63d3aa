hinfmc_test(store_tests LIBRARY hinfmc_store SOURCES store_test.cpp)
