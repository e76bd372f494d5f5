#include "apps/components.hpp"

#include "analytic/register_components.hpp"
#include "bar/register_components.hpp"
#include "dem/register_components.hpp"
#include "fields/register_components.hpp"
#include "samplers/register_components.hpp"

namespace rdea::app {

uq::Registry make_registry() {
  uq::Registry registry;
  uq::register_components(registry);
  samplers::register_components(registry);
  fields::register_components(registry);
  analytic::register_components(registry);
  dem::register_components(registry);
  bar::register_components(registry);
  return registry;
}

}  // namespace rdea::app
