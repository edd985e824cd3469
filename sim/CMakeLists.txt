# intentsim::sim — human model and kinematics, MoGaze HDF5 I/O, scenes, the Bullet world,
# scripted humans and streams.
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(Bullet REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyxml2 REQUIRED)

# Bullet's FindBullet gives variables; wrap them in one imported target.
if(NOT TARGET intentsim_bullet)
  add_library(intentsim_bullet INTERFACE)
  target_include_directories(intentsim_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
  target_link_libraries(intentsim_bullet INTERFACE ${BULLET_LIBRARIES})
endif()

file(GLOB sim_sources CONFIGURE_DEPENDS src/*.cc src/scripted/*.cc)
add_library(intentsim_sim ${sim_sources})
add_library(intentsim::sim ALIAS intentsim_sim)
target_include_directories(intentsim_sim PUBLIC include PRIVATE src)
target_include_directories(intentsim_sim SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(intentsim_sim
  PUBLIC intentsim::predictor Eigen3::Eigen
  PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} intentsim_bullet nlohmann_json::nlohmann_json
          tinyxml2::tinyxml2
          Threads::Threads)
intentsim_set_flags(intentsim_sim)

# Files the binary carries, so the command works from any directory.
intentsim_embed_file(intentsim_sim "${PROJECT_SOURCE_DIR}/assets/human/mogaze_human.json"
                     MoGazeHumanModelJson)
intentsim_embed_file(intentsim_sim "${PROJECT_SOURCE_DIR}/scenes/mogaze.json" MoGazeSceneJson)
intentsim_embed_file(intentsim_sim "${PROJECT_SOURCE_DIR}/scenes/two_tables.json" TwoTablesSceneJson)

if(INTENTSIM_BUILD_RENDER)
  add_subdirectory(render)
endif()
