#pragma once
// Index arithmetic of the paper's self-guidance (Methodology, "Smooth Trajectory Generation with
// Self-Guidance"): while chunk n+1 is denoised, its first floor(t_infer / t_data) actions are
// driven by actions floor(t_interval / t_data) ... of the previous chunk n (its clean suffix),
// and only the rest is sampled with the model's velocity.
#include <cstddef>

namespace aeroact::trajectory {

struct GuidanceWindow {
  size_t prefix_length = 0;     // new chunk: actions [0, prefix_length) are guided
  size_t source_begin = 0;      // previous chunk: actions [source_begin, source_begin + prefix_length)
  size_t paper_source_end = 0;  // floor((t_interval + t_infer) / t_data), as the paper writes it
  bool overlaps() const { return prefix_length > 0; }
};

// t_infer: inference latency; t_interval: time between the two chunks' observations; t_data:
// time between actions; num_actions: p. Floors are taken with a 1e-9 relative tolerance so that
// 0.3 / 0.1 is 3. The copied range has the prefix's length: new action i and previous action
// source_begin + i refer to the same time when t_interval is a multiple of t_data. Where the
// paper's end index would give a range one longer (t_interval not a multiple of t_data), the
// prefix length wins; where the previous chunk ends first, the prefix is shortened.
GuidanceWindow self_guidance_window(double t_infer, double t_interval, double t_data, size_t num_actions);

}  // namespace aeroact::trajectory
