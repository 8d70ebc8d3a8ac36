# sim_host/: host-only simulator (scenarios, world, sweeps, CLI). Standard
# library allowed here (documented deviation, misra_notes/).
find_package(Threads REQUIRED)
add_library(fsmh_sim STATIC
  src/scenario.cpp
  src/sweep.cpp
  src/trace.cpp
  src/geometry.cpp)
target_include_directories(fsmh_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsmh_sim PUBLIC fsmh::lib Threads::Threads PRIVATE fsmh_warnings)

add_executable(fsmh-sim src/main.cpp)
target_link_libraries(fsmh-sim PRIVATE fsmh_sim fsmh_warnings)
