# can_dbc/: fsmh.dbc (the single source of truth of the wire) and the codec
# generated from it at build time by gen_codec.py (standard-library Python),
# plus the hand-written E2E (CRC-8 J1850, alive counter) and the mapping to the
# library's Perception/Command. ECU-side code: no heap, no exceptions, no RTTI,
# no OS, no clock, no mutable statics (tests/can checks the archive).
set(FSMH_PYTHON3 /usr/bin/python3 CACHE FILEPATH "System Python 3 (standard library; canmatrix for the tests)")
if(NOT EXISTS ${FSMH_PYTHON3})
  message(FATAL_ERROR "can_dbc: ${FSMH_PYTHON3} not found (install python3, see scripts/setup.sh)")
endif()

set(FSMH_DBC ${CMAKE_CURRENT_SOURCE_DIR}/fsmh.dbc CACHE INTERNAL "fsmh DBC file")
set(FSMH_CAN_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(FSMH_CAN_GEN_HEADER ${FSMH_CAN_GEN_DIR}/include/fsmh_can/fsmh_codec.hpp)
set(FSMH_CAN_GEN_SOURCE ${FSMH_CAN_GEN_DIR}/src/fsmh_codec.cpp)

add_custom_command(
  OUTPUT ${FSMH_CAN_GEN_HEADER} ${FSMH_CAN_GEN_SOURCE}
  COMMAND ${FSMH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py
          --dbc ${FSMH_DBC} --header ${FSMH_CAN_GEN_HEADER} --source ${FSMH_CAN_GEN_SOURCE}
  DEPENDS ${FSMH_DBC} ${CMAKE_CURRENT_SOURCE_DIR}/gen_codec.py
  COMMENT "Generating the fsmh CAN codec from fsmh.dbc"
  VERBATIM)
add_custom_target(fsmh_can_codec DEPENDS ${FSMH_CAN_GEN_HEADER} ${FSMH_CAN_GEN_SOURCE})

add_library(fsmh_can STATIC
  src/e2e.cpp
  src/mapping.cpp
  ${FSMH_CAN_GEN_SOURCE}
  ${FSMH_CAN_GEN_HEADER})
add_library(fsmh::can ALIAS fsmh_can)
add_dependencies(fsmh_can fsmh_can_codec)
target_include_directories(fsmh_can
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${FSMH_CAN_GEN_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fsmh_can PUBLIC fsmh::lib PRIVATE fsmh_warnings)
target_compile_options(fsmh_can PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics)
set_target_properties(fsmh_can PROPERTIES OUTPUT_NAME fsmh_can)
