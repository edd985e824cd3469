# The `intentsim` command: thin subcommands over library calls. It needs every library,
# the renderer included (the top-level CMakeLists.txt skips this folder without it).
# intentsim_apps holds everything but main(): the subcommands register themselves at static
# initialisation, so it is an object library (every object is linked, none is dropped as
# unreferenced); the CLI fuzz target (tests/fuzz/cli_fuzz.cc) links it too.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB app_sources CONFIGURE_DEPENDS *.cc)
list(REMOVE_ITEM app_sources "${CMAKE_CURRENT_SOURCE_DIR}/main.cc")
add_library(intentsim_apps OBJECT ${app_sources})
target_include_directories(intentsim_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(intentsim_apps PUBLIC intentsim::render intentsim::sim intentsim::predictor
                                            CLI11::CLI11 nlohmann_json::nlohmann_json)
intentsim_set_flags(intentsim_apps)
add_executable(intentsim main.cc)
target_link_libraries(intentsim PRIVATE intentsim_apps)
intentsim_set_flags(intentsim)
