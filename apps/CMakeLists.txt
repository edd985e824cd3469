# The `intentsim` command: thin subcommands over library calls.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB app_sources CONFIGURE_DEPENDS *.cc)
if(NOT INTENTSIM_BUILD_RENDER)
  list(FILTER app_sources EXCLUDE REGEX "cmd_render\\.cc$")
endif()
add_executable(intentsim ${app_sources})
target_link_libraries(intentsim PRIVATE intentsim::sim intentsim::predictor CLI11::CLI11
                                        nlohmann_json::nlohmann_json)
intentsim_set_flags(intentsim)
if(INTENTSIM_BUILD_RENDER)
  target_link_libraries(intentsim PRIVATE intentsim::render)
endif()
