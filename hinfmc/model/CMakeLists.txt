# model/: one trial and what it is made of — the plants and estimators wired together, the
# metric accumulator, the seeded random streams, the certified designs and the calibration.
add_library(hinfmc_model STATIC
  calibration.cpp
  design.cpp
  metric_accumulator.cpp
  random_stream.cpp
  trial.cpp
)
hinfmc_library(hinfmc_model model)
target_link_libraries(hinfmc_model PUBLIC hinfmc_config PRIVATE OpenMP::OpenMP_CXX)
# The noise draws' accept/reject tests (random_stream.cpp) must not change with a fused
# multiply-add: no contraction, whatever flags a build adds.
set_source_files_properties(random_stream.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
