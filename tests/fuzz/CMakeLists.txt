# libFuzzer targets (clang only): configure with -DINTENTSIM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++.
# scripts/fuzz.sh builds and runs them; docs/reliability.md lists them with their corpora.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "INTENTSIM_FUZZ needs clang (libFuzzer); set CMAKE_CXX_COMPILER=clang++")
endif()
find_package(HDF5 REQUIRED COMPONENTS C CXX)
file(GLOB fuzz_sources CONFIGURE_DEPENDS *_fuzz.cc)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE intentsim::sim intentsim::predictor ${HDF5_CXX_LIBRARIES}
                                        ${HDF5_LIBRARIES})
  target_include_directories(${name} SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
