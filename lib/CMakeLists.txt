# lib/: the reference models. Pure C++17: no heap, no exceptions, no RTTI,
# no OS, no clock. Tests prove it (tests/lib/test_no_alloc.cpp, nm check).
add_library(fsmh_lib STATIC
  src/params.cpp
  src/kinematics.cpp
  src/metrics.cpp
  src/controllers.cpp
  src/lateral_command.cpp
  src/reference_models.cpp)
add_library(fsmh::lib ALIAS fsmh_lib)
target_include_directories(fsmh_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(fsmh_lib PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics)
# metrics.hpp's inline metric functions compile in the including file: every user of the library gets
# the options its bits depend on (docs/design.md "Determinism"; the top level sets them for everything).
target_compile_options(fsmh_lib PUBLIC -ffp-contract=off -fno-fast-math)
target_link_libraries(fsmh_lib PRIVATE fsmh_warnings)
set_target_properties(fsmh_lib PROPERTIES OUTPUT_NAME fsmh)
