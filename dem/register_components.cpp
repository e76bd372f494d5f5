#include "dem/register_components.hpp"

#include "dem/models/brazilian_model.hpp"
#include "dem/models/point_load_model.hpp"
#include "dem/models/tension_model.hpp"
#include "dem/models/triaxial_model.hpp"
#include "dem/models/ucs_model.hpp"

namespace rdea::dem {

void register_components(uq::Registry& registry) {
  registry.add_model<UcsModel>();
  registry.add_model<TensionModel>();
  registry.add_model<TriaxialModel>();
  registry.add_model<BrazilianModel>();
  registry.add_model<PointLoadModel>();
}

}  // namespace rdea::dem
