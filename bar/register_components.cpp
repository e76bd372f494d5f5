#include "bar/register_components.hpp"

#include "bar/models/dynamic_bar_model.hpp"

namespace rdea::bar {

void register_components(uq::Registry& registry) {
  registry.add_model<DynamicBarModel>();
}

}  // namespace rdea::bar
