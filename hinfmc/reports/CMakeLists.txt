# reports/: tables, figures (gnuplot), HTML from the typed results vocabulary; never runs
# trials and never reads the database (cli/ hands it what store/ read).
add_library(hinfmc_reports STATIC
  campaign_report.cpp
  document.cpp
  findings.cpp
  gnuplot.cpp
  report_figures.cpp
  report_tables.cpp
  sweep_figures.cpp
  text_file.cpp
  trial_figure.cpp
  worst_case_report.cpp
)
hinfmc_library(hinfmc_reports reports)
find_package(Threads REQUIRED)
target_link_libraries(hinfmc_reports PUBLIC hinfmc_vocabulary nlohmann_json::nlohmann_json
                                     PRIVATE hinfmc_statistics Threads::Threads)

# The reproduction report. The paper's published values live in one data file,
# data/paper_tables.json, compiled in so the binary needs no data directory at run time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/paper_tables.json HINFMC_PAPER_TABLES_JSON)
configure_file(paper_tables_data.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/hinfmc/reports/paper_tables_data.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS data/paper_tables.json)
target_sources(hinfmc_reports PRIVATE reproduction_report.cpp)
target_include_directories(hinfmc_reports PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
