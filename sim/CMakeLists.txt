# sim/: the Simbody arm (and later the plants and estimators). Knows nothing of campaigns.
add_library(hinfmc_sim
  arm.cpp
  arm_closed_form.cpp
  estimators.cpp
  plants.cpp
)
target_include_directories(hinfmc_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hinfmc_sim PUBLIC Eigen3::Eigen)
hinfmc_uses_simbody(hinfmc_sim)
