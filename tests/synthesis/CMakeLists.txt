add_executable(synthesis_tests
  agreement_test.cpp
  lipschitz_test.cpp
  lmi_test.cpp
  synthesis_test.cpp
)
target_link_libraries(synthesis_tests PRIVATE hinfmc_synthesis hinfmc_test_support GTest::gtest_main)
target_compile_definitions(synthesis_tests PRIVATE HINFMC_CSDP_BINARY="/usr/bin/csdp")
gtest_discover_tests(synthesis_tests DISCOVERY_TIMEOUT 60)
