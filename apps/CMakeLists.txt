# The `intentsim` command: thin subcommands over library calls. It needs every library,
# the renderer included (the top-level CMakeLists.txt skips this folder without it).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB app_sources CONFIGURE_DEPENDS *.cc)
add_executable(intentsim ${app_sources})
target_link_libraries(intentsim PRIVATE intentsim::render intentsim::sim intentsim::predictor
                                        CLI11::CLI11 nlohmann_json::nlohmann_json)
intentsim_set_flags(intentsim)
