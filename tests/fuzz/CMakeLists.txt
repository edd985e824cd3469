# libFuzzer targets (clang only): configure with -DINTENTSIM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++.
# scripts/fuzz.sh builds them into build-fuzz and fuzzes them; in a tree that also builds the
# tests, CTest replays each target's corpus and regression inputs (fuzz_replay_<target>).
# docs/reliability.md lists them with their corpora.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "INTENTSIM_FUZZ needs clang (libFuzzer); set CMAKE_CXX_COMPILER=clang++")
endif()
find_package(HDF5 REQUIRED COMPONENTS C CXX)
file(GLOB fuzz_sources CONFIGURE_DEPENDS *_fuzz.cc)
find_package(nlohmann_json 3 REQUIRED)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  # The command line's target needs the command's objects, which need the renderer.
  if(name STREQUAL "cli_fuzz" AND NOT TARGET intentsim_apps)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE intentsim::sim intentsim::predictor ${HDF5_CXX_LIBRARIES}
                                        ${HDF5_LIBRARIES} nlohmann_json::nlohmann_json)
  if(name STREQUAL "cli_fuzz")
    target_link_libraries(${name} PRIVATE intentsim_apps)
  endif()
  target_include_directories(${name} SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  # Every checked-in input once (libFuzzer runs the files it is given and stops): the corpus and
  # the inputs that once failed.
  file(GLOB inputs LIST_DIRECTORIES false CONFIGURE_DEPENDS
       "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*"
                                     "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*")
  if(inputs AND INTENTSIM_BUILD_TESTS)
    add_test(NAME fuzz_replay_${name} COMMAND ${name} ${inputs})
  endif()
endforeach()
