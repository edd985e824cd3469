# intentsim::predictor — stream types, features, baselines, LSTM, evaluation. Eigen only.
file(GLOB predictor_sources CONFIGURE_DEPENDS src/*.cc)
add_library(intentsim_predictor ${predictor_sources})
add_library(intentsim::predictor ALIAS intentsim_predictor)
target_include_directories(intentsim_predictor PUBLIC include PRIVATE src)
target_link_libraries(intentsim_predictor PUBLIC Eigen3::Eigen)
# Evaluation and training work on several recordings at a time (std::thread).
find_package(Threads REQUIRED)
target_link_libraries(intentsim_predictor PRIVATE Threads::Threads)
intentsim_set_flags(intentsim_predictor)

# Model files are HDF5; the dependency stays private (model_io.cc only).
find_package(HDF5 REQUIRED COMPONENTS C CXX)
target_include_directories(intentsim_predictor SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(intentsim_predictor PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
