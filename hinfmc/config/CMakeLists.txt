# config/: the campaign configuration — reading the TOML file, validating every value with
# a message naming the file, table and key, the scenarios and each estimator's settings.
add_library(hinfmc_config STATIC
  config.cpp
  estimator_settings.cpp
  metric_settings.cpp
  plant_settings.cpp
  scenario.cpp
  toml_reader.cpp
)
# toml_reader.hpp includes toml++, a PRIVATE dependency: it stays out of the installed headers.
hinfmc_library(hinfmc_config config PRIVATE_HEADERS toml_reader.hpp)
target_link_libraries(hinfmc_config
  PUBLIC hinfmc_base hinfmc_sim hinfmc_synthesis hinfmc_vocabulary nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus)
