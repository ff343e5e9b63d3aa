# study/: configuration, (later) seeding, batch runner, aggregation, storage — and the CLI.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/study/version.hpp @ONLY)

add_library(hinfmc_study
  argument_parsing.cpp
  campaign_report_input.cpp
  campaign_runner.cpp
  campaign_summary.cpp
  cli.cpp
  config.cpp
  design.cpp
  export_rows.cpp
  linearize_command.cpp
  synth_command.cpp
  trial_command.cpp
  metrics.cpp
  mpi_context.cpp
  output.cpp
  random_stream.cpp
  regress_command.cpp
  reproduce_command.cpp
  run_command.cpp
  result_store.cpp
  scenario.cpp
  statistics.cpp
  trial.cpp
  toml_reader.cpp
)
target_include_directories(hinfmc_study PUBLIC ${PROJECT_SOURCE_DIR}
                                        PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hinfmc_study PUBLIC hinfmc_sim hinfmc_synthesis hinfmc_reports SQLite::SQLite3 OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
                                          CLI11::CLI11 tomlplusplus::tomlplusplus)

message(STATUS "hinfmc: MPI support ${MPI_CXX_FOUND}")
if(MPI_CXX_FOUND)
  target_compile_definitions(hinfmc_study PRIVATE HINFMC_HAVE_MPI)
  target_link_libraries(hinfmc_study PRIVATE MPI::MPI_CXX)
endif()

add_executable(hinfmc main.cpp)
target_link_libraries(hinfmc PRIVATE hinfmc_study)
set_target_properties(hinfmc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
