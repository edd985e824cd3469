# The Python module `intentsim` (pybind11): the package folder intentsim/ with __init__.py and the
# extension _core, laid out in <build>/python so that PYTHONPATH=<build>/python imports it, and
# installed by `cmake --install` into INTENTSIM_PYTHON_INSTALL_DIR. docs/python.md.

# Debian's interpreter is the one python3-numpy, python3-pybind11, python3-pytest and python3-torch
# install into; another python3 earlier on PATH (a pyenv shim, say) would lack them. Override with
# -DPython3_EXECUTABLE=...
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "intentsim: the Python module needs pybind11 (Debian: pybind11-dev "
                      "python3-pybind11, installed by scripts/install-deps.sh); hint: or configure "
                      "with -DINTENTSIM_BUILD_PYTHON=OFF")
endif()
find_package(nlohmann_json 3 REQUIRED)

# The static libraries go into a shared object.
set_target_properties(intentsim_predictor intentsim_sim intentsim_render
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(package_dir "${CMAKE_CURRENT_BINARY_DIR}/intentsim")
# NO_EXTRAS: no link-time optimisation (a serial LTO link of the static libraries for nothing).
pybind11_add_module(intentsim_python MODULE NO_EXTRAS
  src/module.cc src/bind_recording.cc src/bind_predictor.cc src/bind_sim.cc src/bind_render.cc
  # The evaluate JSON of the command, so that evaluate() returns the same structure.
  ${PROJECT_SOURCE_DIR}/apps/evaluation_json.cc)
set_target_properties(intentsim_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${package_dir}")
target_include_directories(intentsim_python PRIVATE src ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(intentsim_python PRIVATE intentsim::render intentsim::sim
                                               intentsim::predictor nlohmann_json::nlohmann_json)
intentsim_set_flags(intentsim_python)
configure_file(intentsim/__init__.py "${package_dir}/__init__.py" COPYONLY)

set(INTENTSIM_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the intentsim package (relative to the prefix)")
install(TARGETS intentsim_python LIBRARY DESTINATION "${INTENTSIM_PYTHON_INSTALL_DIR}/intentsim")
install(FILES intentsim/__init__.py DESTINATION "${INTENTSIM_PYTHON_INSTALL_DIR}/intentsim")

# The pytest suite, run by ctest against the module of this tree (python/tests/conftest.py reads
# the environment); the torch round trip runs when Debian's python3-torch is installed.
if(INTENTSIM_BUILD_TESTS AND TARGET intentsim)
  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_BINARY_DIR}/test-tmp/pytest ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};INTENTSIM_BINARY=$<TARGET_FILE:intentsim>;INTENTSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};INTENTSIM_TEST_TMPDIR=${CMAKE_BINARY_DIR}/test-tmp/python")
endif()
