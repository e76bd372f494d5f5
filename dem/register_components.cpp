#include "dem/register_components.hpp"

#include "dem/models/brazilian_model.hpp"
#include "dem/models/point_load_model.hpp"
#include "dem/models/tension_model.hpp"
#include "dem/models/triaxial_model.hpp"
#include "dem/models/ucs_model.hpp"

namespace rdea::dem {

void register_components(uq::Registry& registry) {
  registry.add_model(UcsModel::info(), [](const uq::BuildContext& c) { return std::make_unique<UcsModel>(c); });
  registry.add_model(TensionModel::info(), [](const uq::BuildContext& c) { return std::make_unique<TensionModel>(c); });
  registry.add_model(TriaxialModel::info(), [](const uq::BuildContext& c) { return std::make_unique<TriaxialModel>(c); });
  registry.add_model(BrazilianModel::info(), [](const uq::BuildContext& c) { return std::make_unique<BrazilianModel>(c); });
  registry.add_model(PointLoadModel::info(), [](const uq::BuildContext& c) { return std::make_unique<PointLoadModel>(c); });
}

}  // namespace rdea::dem
