#include "reach/nn/mlp.h"

namespace reach::nn {

template class Mlp<float>;
template class Mlp<double>;

}  // namespace reach::nn
