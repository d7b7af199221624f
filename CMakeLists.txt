cmake_minimum_required(VERSION 3.25)
project(ite VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Intelligent Trial and Error (Cully et al., Nature 2015)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ITE_WITH_ODE "Build the ODE physics backend and the hexapod" ON)
option(ITE_WITH_RENDER "Build offscreen rendering (MuJoCo's renderer on OSMesa) and ite render" ON)
option(ITE_WITH_MUJOCO "Build the MuJoCo physics backend (needs ITE_WITH_ODE)" ON)
option(ITE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ITE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ITE_WERROR "Treat warnings as errors" OFF)
set(ITE_EXCLUDE "" CACHE STRING "Optional modules (qd-extra, gp) to leave out while they are developed")
option(ITE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(ITE_WITH_PYTHON AUTO CACHE STRING
    "Build the Python module ite (docs/python.md): AUTO (when pybind11 and Python 3 are found), ON or OFF")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
if(NOT ITE_WITH_ODE)
  set(ITE_WITH_RENDER OFF)  # rendering draws the simulated robots
endif()
if(ITE_WITH_ODE)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode>=0.16)
endif()
if(NOT ITE_WITH_ODE)
  set(ITE_WITH_MUJOCO OFF)
endif()
if(ITE_WITH_MUJOCO)
  find_package(mujoco REQUIRED)  # Debian's libmujoco-dev 2.2.2 (its config needs libqhull-dev)
endif()

# warnings for our own code only; third-party headers come in as SYSTEM
add_library(ite_warnings INTERFACE)
target_compile_options(ite_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wno-sign-conversion
  $<$<BOOL:${ITE_WERROR}>:-Werror>)
if(ITE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# the git revision, recorded in outputs
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE ITE_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ITE_GIT_REVISION)
  set(ITE_GIT_REVISION "unknown")
endif()
# re-read the revision after every commit or checkout (maps record it)
if(EXISTS ${CMAKE_SOURCE_DIR}/.git/logs/HEAD)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/.git/logs/HEAD)
endif()

add_subdirectory(src/ite)
add_subdirectory(apps/ite)

if(ITE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOT ITE_WITH_PYTHON STREQUAL "AUTO" AND NOT ITE_WITH_PYTHON)
  message(STATUS "ite: Python module off (ITE_WITH_PYTHON=${ITE_WITH_PYTHON})")
else()
  add_subdirectory(python)
endif()
if(ITE_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
