hinfmc_test(config_tests LIBRARY hinfmc_config SOURCES config_test.cpp)
