# sim/: the Simbody arm (and later the plants and estimators). Knows nothing of campaigns.
add_library(hinfmc_sim STATIC
  arm.cpp
  arm_closed_form.cpp
  estimators.cpp
  plants.cpp
)
hinfmc_library(hinfmc_sim sim)
target_link_libraries(hinfmc_sim PUBLIC Eigen3::Eigen)
hinfmc_uses_simbody(hinfmc_sim)
