find_package(Catch2 2 REQUIRED)
include(Catch)

add_subdirectory(lib)
foreach(part alloc archive bench sim studies port can bus timing report gate budget fuzz freestanding docs capi python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
