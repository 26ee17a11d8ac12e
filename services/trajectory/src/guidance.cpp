#include "aeroact/trajectory/guidance.hpp"

#include <algorithm>
#include <cmath>

namespace aeroact::trajectory {

GuidanceWindow self_guidance_window(double t_infer, double t_interval, double t_data, size_t num_actions) {
  GuidanceWindow w;
  if (!(t_data > 0) || t_infer < 0 || t_interval < 0) return w;
  auto floor_div = [&](double x) { return static_cast<size_t>(std::floor(x / t_data * (1 + 1e-9) + 1e-12)); };
  const size_t prefix = floor_div(t_infer);
  w.source_begin = floor_div(t_interval);
  w.paper_source_end = floor_div(t_interval + t_infer);
  if (w.source_begin >= num_actions) return {0, w.source_begin, w.paper_source_end};
  w.prefix_length = std::min({prefix, num_actions - w.source_begin, num_actions});
  return w;
}

}  // namespace aeroact::trajectory
