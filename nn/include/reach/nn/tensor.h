#pragma once
// Matrix conventions for the networks: one column per sample (feature-major, column-major
// storage), so a batch of B samples is a (features x B) block and a layer is Y = W X + b.
// Buffers are sized for a maximum batch; a smaller batch uses the leftmost columns. Feature
// maps refine this: a sample is a block of columns, one per pixel (conv2d.h).
#include <Eigen/Core>

namespace reach::nn {

template <typename T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <typename T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using MatRef = Eigen::Ref<Mat<T>>;
template <typename T>
using ConstMatRef = Eigen::Ref<const Mat<T>>;

// Training runs in float; the gradient tests instantiate the same code in double.
using Real = float;
using MatR = Mat<Real>;
using VecR = Vec<Real>;

}  // namespace reach::nn
