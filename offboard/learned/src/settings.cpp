#include "aeroact/learned/settings.hpp"

#include "aeroact/config/checked.hpp"
#include "aeroact/inference/engine.hpp"

namespace aeroact::learned {

LearnedSettings settings_of(const config::Config& cfg) {
  LearnedSettings s;
  s.checkpoint = cfg.get<std::string>("inference.model.learned.checkpoint");
  s.threads = static_cast<int>(config::get_number(cfg, "inference.model.learned.threads", config::Bound::Positive));
  const auto history = inference::InferenceSettings::from_config(cfg).history;
  s.service_frames = history.frames;
  s.service_stride = history.stride;
  return s;
}

}  // namespace aeroact::learned
