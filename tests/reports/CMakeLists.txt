add_executable(reports_tests campaign_report_test.cpp document_test.cpp reproduction_test.cpp)
target_link_libraries(reports_tests PRIVATE hinfmc_reports Boost::headers GTest::gtest_main)
# check_html.py is the independent HTML5 well-formedness check the tests run on the pages.
target_compile_definitions(reports_tests PRIVATE
  HINFMC_CHECK_HTML="${CMAKE_CURRENT_SOURCE_DIR}/check_html.py")
gtest_discover_tests(reports_tests DISCOVERY_TIMEOUT 60)
