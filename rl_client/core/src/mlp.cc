#include "reach/rl/mlp.h"

namespace reach::rl {

template class Mlp<float>;
template class Mlp<double>;

}  // namespace reach::rl
