cmake_minimum_required(VERSION 3.25)
project(intentsim VERSION 0.1.0 LANGUAGES C CXX)

# Options ------------------------------------------------------------------------------------------
option(INTENTSIM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(INTENTSIM_TSAN "Build with ThreadSanitizer" OFF)
option(INTENTSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(INTENTSIM_BUILD_BENCHMARKS "Build the Google Benchmark programs under tests/bench" ON)
option(INTENTSIM_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
option(INTENTSIM_BUILD_RENDER "Build the OSMesa renderer (intentsim::render)" ON)
option(INTENTSIM_BUILD_PYTHON "Build the Python module intentsim (pybind11; needs the renderer)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/IntentsimHelpers.cmake)

# Dependencies (Debian 12 packages, see scripts/install-deps.sh) -----------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_subdirectory(predictor)
add_subdirectory(sim)
if(INTENTSIM_BUILD_RENDER)
  add_subdirectory(apps)
else()
  message(STATUS "intentsim: INTENTSIM_BUILD_RENDER is OFF, so the intentsim command is not built")
endif()

if(INTENTSIM_BUILD_TESTS)
  enable_testing()
endif()

# The Python module: not in sanitizer or fuzz trees (a sanitized extension does not load into an
# unsanitized interpreter), and only with the renderer it binds.
if(INTENTSIM_BUILD_PYTHON AND INTENTSIM_BUILD_RENDER AND
   NOT (INTENTSIM_SANITIZE OR INTENTSIM_TSAN OR INTENTSIM_FUZZ))
  add_subdirectory(python)
endif()

if(INTENTSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(INTENTSIM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
