#include "fields/kernels/exponential_kernel.hpp"

namespace rdea::fields {

uq::ComponentInfo ExponentialKernel::info() {
  uq::ComponentInfo info(uq::Kind::kernel, "exponential",
                         "Markov kernel rho = exp(-2 r), r = |d|/theta (rough fields).");
  declare_scale_of_fluctuation(info.params);
  return info;
}

}  // namespace rdea::fields
