# config/: the campaign configuration — reading the TOML file, validating every value with
# a message naming the file, table and key, the scenarios, and each estimator's table
# through its descriptor (estimators/).
add_library(hinfmc_config STATIC
  config.cpp
  metric_settings.cpp
  plant_settings.cpp
  scenario.cpp
)
hinfmc_library(hinfmc_config config)
target_link_libraries(hinfmc_config
  PUBLIC hinfmc_base hinfmc_estimators hinfmc_sim hinfmc_synthesis hinfmc_vocabulary
         nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus)
