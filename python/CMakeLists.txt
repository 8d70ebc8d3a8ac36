# python/: the Python module `fsmh` (a package: fsmh/__init__.py over the extension fsmh._core).
#
# Built into <build>/python/fsmh/ (PYTHONPATH=<build>/python imports it from the build tree) and
# installed by `cmake --install` into <prefix>/${FSMH_PYTHON_INSTALL_DIR}/fsmh. Needs Debian's
# pybind11-dev, python3-dev and python3-numpy (scripts/setup.sh); pandas is optional at run time.
# Without pybind11 or the Python headers the module is not built and tests/python registers one
# test that exits 77 saying so.
set(FSMH_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "The interpreter the module is built for (Debian's: python3-numpy etc. are installed for it)")
set(Python_EXECUTABLE ${FSMH_PYTHON_EXECUTABLE})
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  set(FSMH_PYTHON_MISSING "the Python module needs pybind11-dev and python3-dev for ${FSMH_PYTHON_EXECUTABLE} (bash scripts/setup.sh installs them)"
      CACHE INTERNAL "")
  message(WARNING "FSMH_PYTHON: ${FSMH_PYTHON_MISSING}; the module is not built")
  return()
endif()
set(FSMH_PYTHON_MISSING "" CACHE INTERNAL "")
message(STATUS "FSMH_PYTHON: module for ${Python_EXECUTABLE} ${Python_VERSION}, pybind11 ${pybind11_VERSION}")

include(${PROJECT_SOURCE_DIR}/cmake/fsmh_pic_copy.cmake)
# A PIC copy of lib/ for the shared module (lib's archive stays non-PIC: its budgets measure the code
# an ECU links). sim_host's archive is itself PIC with hidden visibility (sim_host/CMakeLists.txt), so
# the module links that very archive instead of compiling the simulator a second time.
if(NOT TARGET fsmh_lib_pic)
  fsmh_pic_copy(fsmh_lib_pic fsmh_lib OBJECT)
endif()
find_package(Threads REQUIRED)

set(FSMH_PY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fsmh)
pybind11_add_module(fsmh_python_core MODULE
  src/module.cpp
  src/bind_lib.cpp
  src/bind_arrays.cpp
  src/bind_sim.cpp)
set_target_properties(fsmh_python_core PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${FSMH_PY_PACKAGE_DIR})
target_compile_definitions(fsmh_python_core PRIVATE FSMH_VERSION_STRING="${PROJECT_VERSION}")
target_include_directories(fsmh_python_core PRIVATE $<TARGET_PROPERTY:fsmh_sim,INCLUDE_DIRECTORIES>)
# lib's PIC objects (an OBJECT library: linked whole) define every lib symbol the simulator's archive
# needs. The archive is named by its file, not as the target fsmh_sim: the target would bring lib's
# non-PIC archive along as a usage requirement.
add_dependencies(fsmh_python_core fsmh_sim)
target_link_libraries(fsmh_python_core PRIVATE fsmh_lib_pic $<TARGET_FILE:fsmh_sim> Threads::Threads fsmh_warnings)

# The pure-Python part of the package, next to the extension.
file(GLOB FSMH_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fsmh/*.py)
foreach(source ${FSMH_PY_SOURCES})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${FSMH_PY_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# Install: lib/python3.X/dist-packages below the prefix on Debian (its interpreter has
# /usr/local/lib/python3.X/dist-packages on sys.path), the interpreter's site-packages elsewhere.
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
          "import sysconfig; d = 'dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else 'site-packages'; print('lib/python%d.%d/%s' % (*__import__('sys').version_info[:2], d))"
  OUTPUT_VARIABLE FSMH_PYTHON_DEFAULT_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT FSMH_PYTHON_DEFAULT_INSTALL_DIR)
  set(FSMH_PYTHON_DEFAULT_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
endif()
set(FSMH_PYTHON_INSTALL_DIR ${FSMH_PYTHON_DEFAULT_INSTALL_DIR} CACHE STRING
    "Where `cmake --install` puts the package fsmh, relative to the prefix")
install(TARGETS fsmh_python_core LIBRARY DESTINATION ${FSMH_PYTHON_INSTALL_DIR}/fsmh)
install(FILES ${FSMH_PY_SOURCES} DESTINATION ${FSMH_PYTHON_INSTALL_DIR}/fsmh)
