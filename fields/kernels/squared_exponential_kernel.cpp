#include "fields/kernels/squared_exponential_kernel.hpp"

namespace rdea::fields {

uq::ComponentInfo SquaredExponentialKernel::info() {
  uq::ComponentInfo info(uq::Kind::kernel, "squared_exponential",
                         "rho = exp(-pi r^2), r = |d|/theta (the paper's kernel; separable, infinitely smooth).");
  declare_scale_of_fluctuation(info.params);
  return info;
}

}  // namespace rdea::fields
