# The vision layer: frames, background model, target extraction (classical and CNN), data
# sets. No gRPC here (the data set recorder in app/ talks to reach-server).
add_library(reach_vision STATIC
  src/autoencoder_training.cc
  src/background_model.cc
  src/classical_extractor.cc
  src/cnn_extractor.cc
  src/cnn_locator.cc
  src/cnn_training.cc
  src/cylinder_silhouette.cc
  src/dataset.cc
  src/extraction_report.cc
  src/feasible_region.cc
  src/feature_point_autoencoder.cc
  src/frame.cc
  src/occlusion_augmenter.cc
  src/pictures.cc)
target_include_directories(reach_vision PUBLIC include)
target_link_libraries(reach_vision
  PUBLIC reach_common reach_nn Eigen3::Eigen
  PRIVATE opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
add_subdirectory(rpc)
add_subdirectory(app)
