# study/: what users run on campaigns — the campaign runner (plain and sweeps), the
# worst-case search, the paper's reproduction and regression against baselines.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/hinfmc/study/version.hpp @ONLY)

add_library(hinfmc_study STATIC
  campaign_runner.cpp
  regression.cpp
  reproduction_study.cpp
  worst_case.cpp
  worst_case_study.cpp
)
hinfmc_library(hinfmc_study study)
# The generated hinfmc/study/version.hpp: found in the build tree, installed beside the others.
target_include_directories(hinfmc_study PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/hinfmc/study/version.hpp
        DESTINATION include/hinfmc/study)
target_link_libraries(hinfmc_study PUBLIC hinfmc_store
                                   PRIVATE OpenMP::OpenMP_CXX NLopt::nlopt_cxx)
if(MPI_CXX_FOUND)
  target_compile_definitions(hinfmc_study PRIVATE HINFMC_HAVE_MPI)
  target_link_libraries(hinfmc_study PRIVATE MPI::MPI_CXX)
endif()
