#pragma once
// The learned model's settings from the stack's config, in one place for every program that
// loads one (the inference service, aeroact-mission-eval, aeroact-dataset --dagger): the
// checkpoint and libtorch threads (inference.model.learned) and the service's strided history
// (inference.history) the model must fit in. No libtorch here.
#include "aeroact/config/config.hpp"
#include "aeroact/learned/learned_model.hpp"

namespace aeroact::learned {

// Throws config::ConfigError naming a missing or out-of-range key.
LearnedSettings settings_of(const config::Config& cfg);

}  // namespace aeroact::learned
