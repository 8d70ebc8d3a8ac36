# fsmh-sim-mpi: fsmh-sim's command line over MPI ranks (README "Beyond one machine"). Optional: built
# when CMake finds an MPI for C++ (Debian: libopenmpi-dev openmpi-bin, installed by scripts/setup.sh);
# otherwise skipped with a note, and tests/studies' mpi tests exit 77 saying so.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_executable(fsmh-sim-mpi process_mpi.cpp)
  # The C API only: no MPI C++ bindings header (deprecated, and not warning-clean).
  target_compile_definitions(fsmh-sim-mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_link_libraries(fsmh-sim-mpi PRIVATE fsmh_sim_cli fsmh_sim MPI::MPI_CXX fsmh_warnings)
  set(FSMH_HAVE_MPI ON CACHE INTERNAL "fsmh-sim-mpi is built")
  message(STATUS "fsmh-sim-mpi: MPI ${MPI_CXX_VERSION} found (${MPIEXEC_EXECUTABLE})")
else()
  set(FSMH_HAVE_MPI OFF CACHE INTERNAL "fsmh-sim-mpi is built")
  message(STATUS "fsmh-sim-mpi: no MPI found, not built (install libopenmpi-dev openmpi-bin: scripts/setup.sh)")
endif()
