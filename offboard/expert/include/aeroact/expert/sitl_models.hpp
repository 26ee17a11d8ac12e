#pragma once
// The SITL variant's models: the privileged expert, fed the simulator's ground truth by its own
// subscription to each served vehicle's sim/status (topics::kSimStatus). Registered only by
// aeroact-inference-sitl; the production aeroact-inference never links this package.
#include "aeroact/model/registry.hpp"

namespace aeroact::expert {

void register_sitl_models(model::ModelRegistry& registry);

}  // namespace aeroact::expert
