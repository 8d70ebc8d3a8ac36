# port/: the only code that touches an operating system (docs/design.md).
#
# fsmh_port_os: the OS-facing backends of the port layer: SocketCAN bus,
# AF_UNIX datagram bus (host timing run), in-memory loopback bus (header-only), can-utils candump log reader/writer,
# clocks and real-time setup. Host/ECU Linux code: the standard library is
# allowed outside the hot path; SocketCanBus/LoopbackLink send and receive
# do not allocate (tests/port prove it).
find_package(Threads REQUIRED)
add_library(fsmh_port_os STATIC
  src/socketcan_bus.cpp
  src/unix_dgram_bus.cpp
  src/candump_log.cpp
  src/clock.cpp)
add_library(fsmh::port_os ALIAS fsmh_port_os)
# fsmh_can/frame.hpp is header-only; its include folder is used directly so the
# backends do not depend on how can_dbc/ builds its codec.
target_include_directories(fsmh_port_os PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/can_dbc/include)
target_compile_features(fsmh_port_os PUBLIC cxx_std_17)
target_link_libraries(fsmh_port_os PUBLIC Threads::Threads PRIVATE fsmh_warnings)

# fsmh-replay: send a candump log onto SocketCAN (alternative to canplayer).
add_executable(fsmh-replay src/replay_main.cpp)
target_link_libraries(fsmh-replay PRIVATE fsmh_port_os fsmh_warnings)

# fsmh_ecu_core: the ECU core and loop (frames in, reference step, frames out).
# ECU-side: no exceptions, no RTTI; heap-free after construction.
add_library(fsmh_ecu_core STATIC
  src/ecu_core.cpp
  src/ecu_loop.cpp)
add_library(fsmh::ecu_core ALIAS fsmh_ecu_core)
target_include_directories(fsmh_ecu_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(fsmh_ecu_core PRIVATE -fno-exceptions -fno-rtti)
target_link_libraries(fsmh_ecu_core PUBLIC fsmh::can fsmh::lib fsmh_port_os PRIVATE fsmh_warnings)

# fsmh-ecu: the reference as an ECU on SocketCAN (lockstep or real time).
add_executable(fsmh-ecu src/ecu_main.cpp)
target_link_libraries(fsmh-ecu PRIVATE fsmh_ecu_core fsmh_port_os fsmh_warnings)

# fsmh_timing: timing histograms and the JSON report of the real-time loop
# (fsmh-ecu --stats FILE), host-side (standard library at start and end; the
# per-cycle recording allocates nothing).
add_library(fsmh_timing STATIC src/timing_stats.cpp)
target_include_directories(fsmh_timing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fsmh_timing PUBLIC fsmh_ecu_core fsmh_port_os PRIVATE fsmh_warnings)
target_link_libraries(fsmh-ecu PRIVATE fsmh_timing)

# fsmh-stimulus: the simulator's side of the host timing run (scripts/timing.sh):
# a recorded case's perception frames to fsmh-ecu over the AF_UNIX datagram bus.
add_executable(fsmh-stimulus src/stimulus_main.cpp)
target_link_libraries(fsmh-stimulus PRIVATE fsmh_timing fsmh::can fsmh_port_os fsmh_warnings)
