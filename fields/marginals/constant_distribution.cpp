#include "fields/marginals/constant_distribution.hpp"

namespace rdea::fields {

uq::ComponentInfo ConstantDistribution::info() {
  uq::ComponentInfo info(uq::Kind::distribution, "constant",
                         "A constant value (as a field: the uniform sample of traditional DEM).");
  info.params.add("value", uq::ParamType::number).with_unit("as the variable").with_doc("The value.");
  return info;
}

}  // namespace rdea::fields
