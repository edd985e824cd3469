find_package(GTest REQUIRED)
include(GoogleTest)
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/test-tmp")

# A ThreadSanitizer tree (preset tsan) builds one test executable: the files that hold the
# threaded tests (sim::Generate with several threads, generate interrupted and rerun, demo, which
# generates and trains two variants at a time), not every suite for nothing.
if(INTENTSIM_TSAN)
  find_package(HDF5 REQUIRED COMPONENTS C CXX)
  find_package(nlohmann_json 3 REQUIRED)
  intentsim_add_test(NAME threaded_tests
                     SOURCES sim/generate_test.cc apps/demo_test.cc apps/faults_test.cc
                     LIBS intentsim::sim nlohmann_json::nlohmann_json)
  target_include_directories(threaded_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(threaded_tests PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
  target_include_directories(threaded_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
  add_dependencies(threaded_tests intentsim)
  return()
endif()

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
# Tests of the library's internal helpers (hdf5_io.h).
target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)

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
  # The contact survey script on a tiny data set (two seeds, one participant, three actions):
  # one line per seed and no error; a repeated seed is a usage error that says so.
  add_test(NAME contacts_script
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/contacts.sh --bin $<TARGET_FILE:intentsim>
                   --seeds "1 2" --participants 1 --actions 3 --threads 1
                   --out ${CMAKE_CURRENT_BINARY_DIR}/contacts_script)
  set_tests_properties(contacts_script PROPERTIES
    PASS_REGULAR_EXPRESSION "seed 1: [0-9]+ of [1-9][0-9]* frames deeper than 2 cm[^\n]*\nseed 2: "
    FAIL_REGULAR_EXPRESSION "Traceback|contacts.sh:|intentsim [a-z]+:")
  add_test(NAME contacts_script_repeated_seed
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/contacts.sh --bin $<TARGET_FILE:intentsim>
                   --seeds "1 1" --out ${CMAKE_CURRENT_BINARY_DIR}/contacts_script_bad)
  set_tests_properties(contacts_script_repeated_seed PROPERTIES
    PASS_REGULAR_EXPRESSION "contacts.sh: seed 1 given twice")
endif()

if(INTENTSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
