# intentsim::render — OSMesa snapshots of the scene, the human, gaze and predictions; cairo
# overlays, text and the paper's plots; PNG output; videos (FFmpeg).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# Videos: FFmpeg's libraries (Debian: libavcodec-dev, libavformat-dev, libswscale-dev).
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)

file(GLOB render_sources CONFIGURE_DEPENDS src/*.cc)
add_library(intentsim_render ${render_sources})
add_library(intentsim::render ALIAS intentsim_render)
target_include_directories(intentsim_render PUBLIC include PRIVATE src)
# The angle helpers of intentsim::sim (sim/src/angles.h, header-only).
target_include_directories(intentsim_render PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
target_link_libraries(intentsim_render
  PUBLIC intentsim::sim Eigen3::Eigen
  PRIVATE PkgConfig::OSMESA PkgConfig::CAIRO PkgConfig::FFMPEG)
intentsim_set_flags(intentsim_render)
