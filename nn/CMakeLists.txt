# reach_nn: tensors, layers (dense, convolution, spatial soft-argmax), Adam, checkpoint archive.
# Shared by the RL core and the vision layer, so it knows neither.
add_library(reach_nn STATIC
  src/archive_file.cc
  src/binary_io.cc
  src/conv2d.cc
  src/gemm_avx2.cc
  src/keypoint_encoder.cc
  src/mlp.cc
  src/simd_dispatch.cc
  src/spatial_softargmax.cc)
target_include_directories(reach_nn PUBLIC include)
target_link_libraries(reach_nn PUBLIC reach_common Eigen3::Eigen)
# One thread everywhere: the trainer runs one process per core.
target_compile_definitions(reach_nn PUBLIC EIGEN_DONT_PARALLELIZE)
