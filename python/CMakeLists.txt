# The Python module `ite` (docs/python.md): the extension ite._ite (pybind11) over the library in
# src/ite, the pure-Python package python/ite, and the figure scripts python/ite_plot as ite.plot.
# The build tree gets an importable package in ${CMAKE_CURRENT_BINARY_DIR}/ite
# (PYTHONPATH=build/<dir>/python python3 -c "import ite"); `cmake --install` puts it in the
# Python's site-packages under the install prefix (ITE_PYTHON_INSTALL_DIR).

if(ITE_SANITIZE AND ITE_WITH_PYTHON STREQUAL "AUTO")
  message(STATUS "ite: Python module off under ITE_SANITIZE (an ASan extension needs an ASan "
                 "interpreter); pass -DITE_WITH_PYTHON=ON to build it anyway")
  return()
endif()

# Debian's interpreter (with python3-numpy) first, as ite plot does; -DPython3_EXECUTABLE=...
# selects another (e.g. a virtualenv's)
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module ite is built for")
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 QUIET CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(ITE_WITH_PYTHON STREQUAL "AUTO")
    message(STATUS "ite: Python module off: Python 3 development files (python3-dev) or pybind11 "
                   "(pybind11-dev) not found (scripts/install_deps.sh installs them)")
    return()
  endif()
  if(Python3_FOUND)
    set(ite_python_missing "pybind11 (Debian: pybind11-dev)")
  else()
    set(ite_python_missing "Python 3 with its development files (Debian: python3-dev)")
  endif()
  message(FATAL_ERROR "ITE_WITH_PYTHON=${ITE_WITH_PYTHON} but ${ite_python_missing} was not "
                      "found: run scripts/install_deps.sh, or pass -DITE_WITH_PYTHON=OFF")
endif()
message(STATUS "ite: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), "
               "pybind11 ${pybind11_VERSION}")

# the library's static archives go into a shared object (the robots and their engines too)
set(ite_python_libs ite_core ite_qd ite_gp ite_io ite_adapt ite_run ite_robots ite_arm)
foreach(lib ite_hexapod ite_sim ite_mjcf_robot ite_render)
  if(TARGET ${lib})
    list(APPEND ite_python_libs ${lib})
  endif()
endforeach()
set_target_properties(${ite_python_libs} PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(ite_python MODULE NO_EXTRAS
  bindings/module.cpp
  bindings/qd.cpp
  bindings/adapt.cpp
  bindings/robots.cpp)
target_link_libraries(ite_python PRIVATE ite::core ite::qd ite::gp ite::io ite::adapt ite::run
                      ite::robots $<$<TARGET_EXISTS:ite_hexapod>:ite::hexapod> ite_warnings)
# the hexapod's observation model (run_adaptation(noise="paper")) when the build has it
target_compile_definitions(ite_python PRIVATE
                           $<$<TARGET_EXISTS:ite_hexapod>:ITE_PY_WITH_HEXAPOD=1>)
target_include_directories(ite_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(ite_python PROPERTIES
  OUTPUT_NAME _ite
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/ite)

# the pure-Python part, copied next to the extension (re-copied when a file changes)
file(GLOB ite_py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ite/*.py)
file(GLOB ite_plot_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ite_plot/*.py)
foreach(f ${ite_py_sources})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/ite/${name} COPYONLY)
endforeach()
foreach(f ${ite_plot_sources})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/ite/ite_plot/${name} COPYONLY)
endforeach()

# site-packages relative to the prefix, from the interpreter's own scheme (Debian's posix_local
# scheme adds a "local/" that the prefix /usr/local already holds)
if(NOT DEFINED ITE_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
      "import sysconfig; s = sysconfig.get_default_scheme(); p = sysconfig.get_path('platlib', s, vars={'platbase': '@', 'base': '@'}); p = p[2:]; print(p[6:] if s == 'posix_local' and p.startswith('local/') else p, end='')"
    OUTPUT_VARIABLE ite_python_site RESULT_VARIABLE ite_python_site_rc)
  if(NOT ite_python_site_rc EQUAL 0 OR ite_python_site STREQUAL "")
    set(ite_python_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
  endif()
  set(ITE_PYTHON_INSTALL_DIR ${ite_python_site} CACHE STRING
      "Where cmake --install puts the Python package ite, relative to the install prefix")
endif()
install(TARGETS ite_python LIBRARY DESTINATION ${ITE_PYTHON_INSTALL_DIR}/ite)
install(FILES ${ite_py_sources} DESTINATION ${ITE_PYTHON_INSTALL_DIR}/ite)
install(FILES ${ite_plot_sources} DESTINATION ${ITE_PYTHON_INSTALL_DIR}/ite/ite_plot)

if(ITE_BUILD_TESTS)
  # the C++ side of the equality tests: MAP-Elites and the adapters run from C++ on the tests'
  # toy task
  add_executable(ite_py_reference tests/reference_run.cpp)
  target_link_libraries(ite_py_reference PRIVATE ite::core ite::qd ite::io ite::adapt
                        ite_warnings)
  set(ite_py_env
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "MPLBACKEND=Agg"
    "ITE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "ITE_PY_REFERENCE=$<TARGET_FILE:ite_py_reference>"
    "ITE_CLI=$<$<TARGET_EXISTS:ite>:$<TARGET_FILE:ite>>")
  foreach(name map map_elites adapt errors robots map_run plot examples)
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py)
    set(labels "python;unit")
    if(name STREQUAL "examples")
      set(labels "python;integration")
    endif()
    set_tests_properties(python.${name} PROPERTIES LABELS "${labels}" ENVIRONMENT "${ite_py_env}"
                         TIMEOUT 300)
  endforeach()
endif()
