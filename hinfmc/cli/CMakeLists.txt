# cli/: the hinfmc executable — argument parsing, the subcommands and printing. It joins
# study/ (running and reading campaigns) and reports/ (writing them up).
# CLI11 is the command line's alone: no library of the installed package links it.
find_package(CLI11 REQUIRED)
add_library(hinfmc_cli STATIC
  argument_parsing.cpp
  cli.cpp
  linearize_command.cpp
  regress_command.cpp
  report_command.cpp
  reproduce_command.cpp
  run_command.cpp
  summary_tables.cpp
  synth_command.cpp
  trial_command.cpp
  worst_case_command.cpp
)
target_include_directories(hinfmc_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hinfmc_cli PUBLIC hinfmc_study hinfmc_reports CLI11::CLI11)

add_executable(hinfmc main.cpp)
target_link_libraries(hinfmc PRIVATE hinfmc_cli)
# Installed as hinfmc::hinfmc; hinfmc_cli is linked into it and not installed.
install(TARGETS hinfmc EXPORT hinfmcTargets RUNTIME DESTINATION bin)
