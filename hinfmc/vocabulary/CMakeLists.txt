# vocabulary/: the results vocabulary shared by the campaign layers and reports/ — estimators, metrics,
# the series row, the typed campaign summary and the reproduction record, each declared once.
add_library(hinfmc_vocabulary STATIC vocabulary.cpp name_rule.cpp)
hinfmc_library(hinfmc_vocabulary vocabulary)
target_link_libraries(hinfmc_vocabulary PUBLIC hinfmc_statistics nlohmann_json::nlohmann_json)
