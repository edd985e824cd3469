find_package(GTest REQUIRED)
include(GoogleTest)
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/test-tmp")

# One test executable per library folder; every *_test.cc in it belongs to it.
file(GLOB predictor_tests CONFIGURE_DEPENDS predictor/*_test.cc)
if(predictor_tests)
  intentsim_add_test(NAME predictor_tests SOURCES ${predictor_tests} LIBS intentsim::predictor)
  # Model file tests edit saved models with the HDF5 C++ API (malformed files the writer never
  # produces).
  find_package(HDF5 REQUIRED COMPONENTS C CXX)
  target_include_directories(predictor_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(predictor_tests PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
endif()

file(GLOB sim_tests CONFIGURE_DEPENDS sim/*_test.cc sim/*_util.cc)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
intentsim_add_test(NAME sim_tests SOURCES ${sim_tests} LIBS intentsim::sim)
# Tests write MoGaze files directly with the HDF5 C++ API (not through the project's writer).
target_include_directories(sim_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sim_tests PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})

if(INTENTSIM_BUILD_RENDER)
  file(GLOB render_tests CONFIGURE_DEPENDS render/*_test.cc)
  intentsim_add_test(NAME render_tests SOURCES ${render_tests} LIBS intentsim::render)
  # The command tests run the `intentsim` binary.
  add_dependencies(render_tests intentsim)
endif()

file(GLOB app_tests CONFIGURE_DEPENDS apps/*_test.cc)
if(app_tests AND TARGET intentsim)
  find_package(nlohmann_json 3 REQUIRED)
  intentsim_add_test(NAME app_tests SOURCES ${app_tests} LIBS intentsim::sim nlohmann_json::nlohmann_json)
  add_dependencies(app_tests intentsim)
endif()

# The shipped regression episodes, run as a user runs them.
if(TARGET intentsim)
  file(GLOB episode_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/scenes/episodes/*.json")
  add_test(NAME episode_suite COMMAND intentsim check --quiet ${episode_files})
endif()

if(INTENTSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
