# Shared CMake helpers: compile flags, file embedding and test registration.

# Warnings and sanitizer flags for one target. Targets opt in; nothing is set globally.
function(intentsim_set_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  # GCC 12's -Wrestrict misfires on std::string concatenation inlined at -O3 (GCC bug 105329,
  # libstdc++ char_traits.h); nothing in the project triggers it for real.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  # A unity build (the sanitizer presets) joins sources, so a class of one source whose members
  # use that source's anonymous namespace (World::Impl in world.cc) no longer sits in the main
  # file, which GCC reports; the class is still defined in one place only.
  if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
  if(INTENTSIM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(INTENTSIM_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                             -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(INTENTSIM_TSAN)
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()

# Embeds a text file into a target as `std::string_view <symbol>()` in namespace intentsim::embedded.
# The file is read at build time, so the binary works from any directory.
function(intentsim_embed_file target file symbol)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/embedded/${symbol}.cc")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -DIN=${file} -DOUT=${out} -DSYMBOL=${symbol}
            -P "${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake"
    DEPENDS "${file}" "${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake"
    COMMENT "Embedding ${file}")
  target_sources(${target} PRIVATE "${out}")
endfunction()

# Adds one GoogleTest executable and registers its tests with CTest.
#   intentsim_add_test(NAME name SOURCES a.cc b.cc LIBS lib...)
function(intentsim_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gmock GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(${T_NAME} PRIVATE
    INTENTSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    INTENTSIM_TEST_TMPDIR="${CMAKE_BINARY_DIR}/test-tmp"
    INTENTSIM_BINARY="$<TARGET_FILE:intentsim>")
  intentsim_set_flags(${T_NAME})
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
