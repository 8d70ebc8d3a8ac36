# sim_host/: host-only simulator (scenarios, world, sweeps, CLI). Standard
# library allowed here (documented deviation, misra_notes/).
find_package(Threads REQUIRED)
add_library(fsmh_sim STATIC
  src/world.cpp
  src/runner.cpp
  src/fast_path.cpp
  src/fast_path_tail.cpp
  src/fast_path_tau.cpp
  src/known_command.cpp
  src/large_pages.cpp
  src/scenario_cut_in.cpp
  src/scenario_cut_in_occupied.cpp
  src/scenario_cut_out.cpp
  src/scenario_car_following.cpp
  src/grids.cpp
  src/sweep.cpp
  src/outputs.cpp
  src/outputs_csv.cpp
  src/cases_stream.cpp
  src/outputs_occupied.cpp
  src/trace.cpp
  src/bus_transport.cpp
  src/overrides.cpp
  src/sensor.cpp
  src/study.cpp
  src/study_writer.cpp
  src/distribute.cpp)
target_include_directories(fsmh_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsmh_sim PUBLIC fsmh::lib fsmh::can fsmh::ecu_core fsmh_port_os Threads::Threads PRIVATE fsmh_warnings)
# Position-independent with hidden symbols, so that the Python module (python/) links this very archive
# rather than compiling the simulator again: fsmh-sim is a PIE anyway, and with hidden visibility the
# code is PIE code in all but a handful of instructions (sweep instruction counts within 0.0012 %).
set_target_properties(fsmh_sim PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                          VISIBILITY_INLINES_HIDDEN ON)

# The command line, shared by fsmh-sim (one process) and fsmh-sim-mpi (MPI ranks, sim_host/mpi/): each
# executable adds the process group it runs in (src/process_single.cpp or mpi/process_mpi.cpp).
add_library(fsmh_sim_cli OBJECT src/main.cpp src/cli_options.cpp src/cli_study.cpp)
target_link_libraries(fsmh_sim_cli PUBLIC fsmh_sim PRIVATE fsmh_warnings)

add_executable(fsmh-sim src/process_single.cpp)
target_link_libraries(fsmh-sim PRIVATE fsmh_sim_cli fsmh_sim fsmh_warnings)

# fsmh-sim-mpi: optional. Found -> built (and the `mpi` tests run); not found -> not built, and the mpi
# tests exit 77 saying so. scripts/setup.sh installs Debian's libopenmpi-dev and openmpi-bin.
add_subdirectory(mpi)

# fsmh-report (host tool, /usr/bin/python3 + Debian's matplotlib/numpy/scipy): the entry script and its
# fsmh_report package copied next to fsmh-sim, which it runs for the cut-in's illustrative case by default.
# Usage: fsmh-report SWEEP_DIR [--sim FSMH_SIM], or fsmh-report DIR... --combined OUT.
configure_file(report/fsmh-report ${CMAKE_CURRENT_BINARY_DIR}/fsmh-report COPYONLY)
file(GLOB FSMH_REPORT_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/fsmh_report/*.py)
foreach(module ${FSMH_REPORT_MODULES})
  get_filename_component(name ${module} NAME)
  configure_file(${module} ${CMAKE_CURRENT_BINARY_DIR}/fsmh_report/${name} COPYONLY)
endforeach()
