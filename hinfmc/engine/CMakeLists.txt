# engine/: runs trials of any kind over OpenMP threads and MPI ranks in blocks, and hands
# each finished block, in trial order, to a writer thread.
add_library(hinfmc_engine STATIC
  block_codec.cpp
  block_plan.cpp
  block_writer.cpp
  campaign_engine.cpp
  mpi_context.cpp
)
hinfmc_library(hinfmc_engine engine)
target_link_libraries(hinfmc_engine PUBLIC hinfmc_model PRIVATE OpenMP::OpenMP_CXX)
message(STATUS "hinfmc: MPI support ${MPI_CXX_FOUND}")
if(MPI_CXX_FOUND)
  target_compile_definitions(hinfmc_engine PRIVATE HINFMC_HAVE_MPI)
  target_link_libraries(hinfmc_engine PRIVATE MPI::MPI_CXX)
endif()
