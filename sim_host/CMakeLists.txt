# sim_host/: host-only simulator (scenarios, world, sweeps, CLI). Standard
# library allowed here (documented deviation, misra_notes/).
add_library(fsmh_sim STATIC
  src/scenario.cpp)
target_include_directories(fsmh_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsmh_sim PUBLIC fsmh::lib PRIVATE fsmh_warnings)
