# study/: the campaign model (configuration, scenarios, the design), seeding, trials, the
# engine and its store (writer, reader, summary), shard merging and the reproduction study.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/study/version.hpp @ONLY)

add_library(hinfmc_study
  campaign_runner.cpp
  campaign_summary.cpp
  config.cpp
  design.cpp
  metrics.cpp
  mpi_context.cpp
  output.cpp
  random_stream.cpp
  reproduction_study.cpp
  result_database.cpp
  result_reader.cpp
  result_store.cpp
  scenario.cpp
  shard_merge.cpp
  trial.cpp
  toml_reader.cpp
)
target_include_directories(hinfmc_study PUBLIC ${PROJECT_SOURCE_DIR}
                                               ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hinfmc_study
  PUBLIC hinfmc_sim hinfmc_synthesis hinfmc_vocabulary hinfmc_statistics SQLite::SQLite3
         nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)

message(STATUS "hinfmc: MPI support ${MPI_CXX_FOUND}")
if(MPI_CXX_FOUND)
  target_compile_definitions(hinfmc_study PRIVATE HINFMC_HAVE_MPI)
  target_link_libraries(hinfmc_study PRIVATE MPI::MPI_CXX)
endif()
