# c_api/: the C ABI of the controllers (include/fsmh_c.h), over lib/.
#
#   libfsmh_c.so.<ABI>  shared library, SONAME libfsmh_c.so.1; exports exactly the functions of
#                       fsmh_c.h (hidden visibility everywhere else); no libstdc++ dependency
#   libfsmh_c.a         static library: lib/ and the adapter partially linked into one object whose
#                       hidden symbols are made local, so it, too, defines nothing but the ABI
#                       (link it with -lm; no C++ runtime needed)
#
# lib/'s rules hold for the adapter (no heap, no exceptions, no RTTI, no OS, no mutable statics):
# tests/capi proves them on both libraries.
include(${PROJECT_SOURCE_DIR}/cmake/fsmh_pic_copy.cmake)

# lib/ once more, as PIC with hidden visibility (the original libfsmh.a is unchanged).
fsmh_pic_copy(fsmh_lib_pic fsmh_lib OBJECT)

add_library(fsmh_c_objects OBJECT src/fsmh_c.cpp)
set_target_properties(fsmh_c_objects PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(fsmh_c_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(fsmh_c_objects PRIVATE $<TARGET_PROPERTY:fsmh_lib,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(fsmh_c_objects PRIVATE -fno-exceptions -fno-rtti -fno-threadsafe-statics)
target_compile_definitions(fsmh_c_objects PRIVATE FSMH_C_BUILDING=1
  FSMH_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} FSMH_VERSION_MINOR=${PROJECT_VERSION_MINOR}
  FSMH_VERSION_PATCH=${PROJECT_VERSION_PATCH} FSMH_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(fsmh_c_objects PRIVATE fsmh_warnings)

set(FSMH_C_ABI_VERSION 1)  # = FSMH_C_ABI_VERSION in fsmh_c.h (tests/capi checks that they agree)

# --- shared ----------------------------------------------------------------------------------
add_library(fsmh_c_shared SHARED $<TARGET_OBJECTS:fsmh_c_objects> $<TARGET_OBJECTS:fsmh_lib_pic>)
set_target_properties(fsmh_c_shared PROPERTIES OUTPUT_NAME fsmh_c VERSION ${PROJECT_VERSION}
                                               SOVERSION ${FSMH_C_ABI_VERSION})
target_include_directories(fsmh_c_shared INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Every reference resolved at link time (-z defs); libstdc++ dropped since nothing uses it.
target_link_options(fsmh_c_shared PRIVATE -Wl,--as-needed -Wl,-z,defs)
target_link_libraries(fsmh_c_shared PRIVATE m)
add_library(fsmh::c_shared ALIAS fsmh_c_shared)

# --- static ----------------------------------------------------------------------------------
# ld -r merges the objects into one; objcopy --localize-hidden turns every hidden symbol (all of
# lib/'s C++ names) into a local one, leaving the ABI's functions as the only global definitions,
# and --remove-section=.group dissolves the COMDAT groups of inline functions (fsmh::R, std::array's
# operator[] in a -O0 build) into plain sections: left as groups, a program that also links
# libfsmh.a would keep its own copy of each group, discard ours, and fail to link our now-local
# references into the discarded sections (tests/capi check_exports.py: comdat).
find_program(FSMH_OBJCOPY NAMES objcopy REQUIRED)
if(NOT CMAKE_LINKER)
  find_program(CMAKE_LINKER ld REQUIRED)
endif()
set(FSMH_C_STATIC ${CMAKE_CURRENT_BINARY_DIR}/libfsmh_c.a)
set(FSMH_C_MERGED ${CMAKE_CURRENT_BINARY_DIR}/fsmh_c_merged.o)
add_custom_command(OUTPUT ${FSMH_C_STATIC}
  COMMAND ${CMAKE_LINKER} -r -o ${FSMH_C_MERGED} $<TARGET_OBJECTS:fsmh_c_objects> $<TARGET_OBJECTS:fsmh_lib_pic>
  COMMAND ${FSMH_OBJCOPY} --localize-hidden --remove-section=.group ${FSMH_C_MERGED}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${FSMH_C_STATIC}
  COMMAND ${CMAKE_AR} rcs ${FSMH_C_STATIC} ${FSMH_C_MERGED}
  DEPENDS fsmh_c_objects fsmh_lib_pic $<TARGET_OBJECTS:fsmh_c_objects> $<TARGET_OBJECTS:fsmh_lib_pic>
  COMMAND_EXPAND_LISTS
  COMMENT "Archiving libfsmh_c.a (one object, only the C ABI global)")
add_custom_target(fsmh_c_static_archive ALL DEPENDS ${FSMH_C_STATIC})
add_library(fsmh_c_static STATIC IMPORTED GLOBAL)
set_target_properties(fsmh_c_static PROPERTIES IMPORTED_LOCATION ${FSMH_C_STATIC}
                                               INTERFACE_INCLUDE_DIRECTORIES ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               INTERFACE_LINK_LIBRARIES m)
add_dependencies(fsmh_c_static fsmh_c_static_archive)
add_library(fsmh::c_static ALIAS fsmh_c_static)

# --- install: header, both libraries, a pkg-config file --------------------------------------
include(GNUInstallDirs)
install(FILES include/fsmh_c.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS fsmh_c_shared LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${FSMH_C_STATIC} DESTINATION ${CMAKE_INSTALL_LIBDIR})
configure_file(fsmh_c.pc.in ${CMAKE_CURRENT_BINARY_DIR}/fsmh_c.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fsmh_c.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
