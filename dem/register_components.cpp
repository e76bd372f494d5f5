#include "dem/register_components.hpp"

#include "dem/models/ucs_model.hpp"

namespace rdea::dem {

void register_components(uq::Registry& registry) {
  registry.add_model(UcsModel::info(), [](const uq::BuildContext& c) { return std::make_unique<UcsModel>(c); });
}

}  // namespace rdea::dem
