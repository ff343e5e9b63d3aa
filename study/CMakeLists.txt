# study/: the campaign model (configuration, scenarios, the design), seeding, trials, the
# engine and its store (writer, reader, summary), shard merging and the reproduction study.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/study/version.hpp @ONLY)

add_library(hinfmc_study STATIC
  block_codec.cpp
  block_plan.cpp
  block_writer.cpp
  calibration.cpp
  campaign_engine.cpp
  campaign_runner.cpp
  campaign_store.cpp
  campaign_summary.cpp
  config.cpp
  design.cpp
  estimator_settings.cpp
  metrics.cpp
  mpi_context.cpp
  output.cpp
  random_stream.cpp
  regression.cpp
  reproduction_study.cpp
  result_database.cpp
  result_reader.cpp
  result_store.cpp
  scenario.cpp
  shard_merge.cpp
  trial.cpp
  toml_reader.cpp
  worst_case.cpp
)
# toml_reader.hpp includes toml++, a PRIVATE dependency: it stays out of the installed headers.
hinfmc_library(hinfmc_study study PRIVATE_HEADERS toml_reader.hpp)
# The generated study/version.hpp: found in the build tree, installed beside the others.
target_include_directories(hinfmc_study PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/study/version.hpp DESTINATION include/study)
target_link_libraries(hinfmc_study
  PUBLIC hinfmc_sim hinfmc_synthesis hinfmc_vocabulary hinfmc_statistics SQLite::SQLite3
         nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus NLopt::nlopt_cxx)

message(STATUS "hinfmc: MPI support ${MPI_CXX_FOUND}")
if(MPI_CXX_FOUND)
  target_compile_definitions(hinfmc_study PRIVATE HINFMC_HAVE_MPI)
  target_link_libraries(hinfmc_study PRIVATE MPI::MPI_CXX)
endif()
