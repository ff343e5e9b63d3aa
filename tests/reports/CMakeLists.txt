add_executable(reports_tests campaign_report_test.cpp document_test.cpp gnuplot_test.cpp reproduction_test.cpp)
target_link_libraries(reports_tests PRIVATE hinfmc_reports Boost::headers GTest::gtest_main)
# check_html.py is the independent HTML5 well-formedness check the tests run on the pages.
target_compile_definitions(reports_tests PRIVATE
  HINFMC_CHECK_HTML="${CMAKE_CURRENT_SOURCE_DIR}/check_html.py")
gtest_discover_tests(reports_tests DISCOVERY_TIMEOUT 60)
# The report as a reader first sees it: findings first, its figure above the fold of a
# 1400 x 900 headless-Chromium screenshot.
add_test(NAME reports.findings_above_the_fold
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/findings_above_the_fold.py $<TARGET_FILE:hinfmc>)
set_tests_properties(reports.findings_above_the_fold PROPERTIES TIMEOUT 300)
