# The executable as a user runs it: bad input, faults, every subcommand's outputs.
hinfmc_test(cli_tests LIBRARY hinfmc_study SOURCES
  cli_bad_input_test.cpp
  cli_directory_ownership_test.cpp
  cli_exit_codes_test.cpp
  cli_campaign_test.cpp
  cli_fault_test.cpp
  cli_flags_test.cpp
  cli_hostile_names_test.cpp
  cli_integrity_test.cpp
  cli_linearize_test.cpp
  cli_regress_test.cpp
  cli_small_print_test.cpp
  cli_trial_test.cpp)
target_link_libraries(cli_tests PRIVATE SQLite::SQLite3)
# Peak memory at the documented limits: 10^8 trials (stopped by SIGINT) and its resume
# stay within 50 MB of a 1000-trial run.
add_test(NAME cli.memory_at_the_stated_limits
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/memory_at_limits.py $<TARGET_FILE:hinfmc> 8)
set_tests_properties(cli.memory_at_the_stated_limits PROPERTIES TIMEOUT 300)
# A signal stops a 1000-point sweep in bounded time, with its summary written.
add_test(NAME cli.signal_stops_a_large_sweep
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/signal_sweep.py $<TARGET_FILE:hinfmc> 4)
set_tests_properties(cli.signal_stops_a_large_sweep PROPERTIES TIMEOUT 300)
