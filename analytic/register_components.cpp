#include "analytic/register_components.hpp"

#include "analytic/models/ishigami_model.hpp"
#include "analytic/models/linear_model.hpp"

namespace rdea::analytic {

void register_components(uq::Registry& registry) {
  registry.add_model<LinearModel>();
  registry.add_model<IshigamiModel>();
}

}  // namespace rdea::analytic
