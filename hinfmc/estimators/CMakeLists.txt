# estimators/: one file per estimator — its settings (read, validated, stored), how they
# resolve for a scenario into a plan, and the plan's batch kernel and reference class — and
# the registry the configuration, the design step, calibration and the trial loop iterate.
add_library(hinfmc_estimators STATIC
  adaptive_ekf.cpp
  calibration_settings.cpp
  direct.cpp
  ekf.cpp
  hinf_observer.cpp
  imm.cpp
  kalman_noise.cpp
  registry.cpp
  ukf.cpp
)
hinfmc_library(hinfmc_estimators estimators)
target_link_libraries(hinfmc_estimators
  PUBLIC hinfmc_base hinfmc_sim hinfmc_vocabulary nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus)
