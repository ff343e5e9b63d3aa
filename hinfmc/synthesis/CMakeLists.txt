# synthesis/: LMIs, the Ipopt LMI solver, certificates, SDPA export, Lipschitz estimates.
# Depends on Eigen, Ipopt and nlohmann_json only (no Simbody, nothing from sim/ or study/).
add_library(hinfmc_synthesis STATIC
  certificate.cpp
  formulations.cpp
  ipopt_lmi_solver.cpp
  json.cpp
  lipschitz.cpp
  lmi.cpp
  log_det_barrier.cpp
  sdpa.cpp
  synthesize.cpp
)
hinfmc_library(hinfmc_synthesis synthesis)
# Ipopt's headers are third-party: SYSTEM keeps their warnings out of the build log.
target_include_directories(hinfmc_synthesis SYSTEM PRIVATE ${IPOPT_INCLUDE_DIRS})
target_link_libraries(hinfmc_synthesis
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::IPOPT)
