# reports/: tables, figures (gnuplot), HTML. Reads results; never runs trials.
add_library(hinfmc_reports
  gnuplot.cpp
  trial_figure.cpp
)
target_include_directories(hinfmc_reports PUBLIC ${PROJECT_SOURCE_DIR})
