# vocabulary/: the results vocabulary shared by study/ and reports/ — estimators, metrics,
# the series row, the typed campaign summary and the reproduction record, each declared once.
add_library(hinfmc_vocabulary vocabulary.cpp)
target_include_directories(hinfmc_vocabulary PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hinfmc_vocabulary PUBLIC hinfmc_statistics nlohmann_json::nlohmann_json)
