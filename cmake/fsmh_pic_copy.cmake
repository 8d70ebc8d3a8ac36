# fsmh_pic_copy(<name> <original> [OBJECT|STATIC])
#
# A copy of the static library <original>, compiled as position-independent code with hidden
# visibility, for the artefacts that are shared objects: the C ABI's libfsmh_c.so (c_api/) and the
# Python module (python/). Same sources, include folders, definitions and options as the original
# (read from its target properties, so the copy follows the original's source list), compiled a
# second time. The original stays as it is: lib/'s instruction and stack budgets measure the code an
# ECU links, not PIC code. (sim_host's archive needs no copy: it is PIC itself, see its CMakeLists.)
function(fsmh_pic_copy name original kind)
  get_target_property(sources ${original} SOURCES)
  get_target_property(source_dir ${original} SOURCE_DIR)
  set(absolute)
  foreach(s IN LISTS sources)
    if(IS_ABSOLUTE "${s}")
      list(APPEND absolute "${s}")
    else()
      list(APPEND absolute "${source_dir}/${s}")
    endif()
  endforeach()
  add_library(${name} ${kind} EXCLUDE_FROM_ALL ${absolute})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
  # The original's usage requirements, evaluated transitively (its own and its dependencies').
  target_include_directories(${name} PRIVATE $<TARGET_PROPERTY:${original},INCLUDE_DIRECTORIES>)
  target_compile_definitions(${name} PRIVATE $<TARGET_PROPERTY:${original},COMPILE_DEFINITIONS>)
  target_compile_options(${name} PRIVATE $<TARGET_PROPERTY:${original},COMPILE_OPTIONS>)
  # Whatever the original generates (headers of its dependencies) exists before the copy compiles.
  add_dependencies(${name} ${original})
endfunction()
