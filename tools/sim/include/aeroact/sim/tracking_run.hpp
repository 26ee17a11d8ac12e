#pragma once
// Closed-loop tracking runs in the simulator (batch, no DDS): a stand-in policy observes the
// vehicle every `period` seconds and sends the chunk that labels a known path from that moment;
// the chunk arrives `latency` seconds later and goes through the tracker's hand-off; the tracker
// flies the simulated vehicle on ground truth. Used by tests and by aeroact-bench-tracker.
#include <functional>
#include <string>
#include <vector>

#include "aeroact/sim/simulator.hpp"
#include "aeroact/tracker/tracker.hpp"

namespace aeroact::sim {

struct PathCase {
  std::string name;
  std::function<trajectory::TrajectoryPoint(double t)> path;  // world frame, t from 0
  double duration = 10;
};

// Hover, circle, figure-8 and random smooth paths (seeded) at a given speed.
PathCase hover_case(double duration = 8);
PathCase circle_case(double speed, double radius = 2.0, double duration = 12);
PathCase line_case(double speed, double duration = 8);  // straight along +x, 1.5 m up (a search's dash)
PathCase figure8_case(double speed, double duration = 16);
PathCase random_case(double speed, uint64_t seed, double duration = 12);

struct Delivery {
  double period = 0.5;     // a new chunk this often (1/f_server)
  double latency = 0.2;    // observation -> arrival
  bool compensate = true;  // false: the chunk is executed from its arrival, as if fresh
  // The stand-in policy corrects the offset it observes (as a closed-loop policy does); false:
  // it only re-states the path (open loop), isolating the hand-off from the policy's loop.
  bool correct_offset = true;
  // With compensate: the stand-in plans from where the vehicle will be (trajectory/execution.hpp):
  // t_exec = t_obs + latency + plan_margin_s, from the reference its own sent chunks set there,
  // and the tracker switches at t_exec. false: planned from the observation, executed from t_obs.
  bool plan_ahead = false;
  double plan_margin_s = 0.02;
  // Each control command reaches the flight controller this long after it was computed (the
  // transport and the safety monitor's forwarding in the live stack).
  double command_delay_s = 0;
  // The first this many chunks are planned (the stand-in chains the next onto them) but never
  // arrive: lost on the link, sent before the tracker's reader matched.
  int lose_first = 0;
  // The vehicle starts hovering where the path starts (a hand-over from a hover) instead of
  // already moving along it.
  bool start_at_rest = false;
};

struct TrackingResult {
  double rmse = 0, max_error = 0;                  // vehicle vs path, after the first second
  double reference_rmse = 0;                       // vehicle vs the tracker's reference
  double peak_accel_jump = 0, peak_jerk_jump = 0;  // in the reference at chunk switches
  int accepted = 0, refused = 0;
  std::vector<double> solve_times;  // s, per control tick
  uint64_t fallbacks = 0;
  bool collided = false;
  std::string first_refusal;
  // Attitude: the largest tilt beyond what the reference demands (the tilt of its a + g), and the
  // RMS body rate about x and y, after the first second - a limit cycle shows in both.
  double max_tilt_excess_deg = 0, rms_roll_pitch_rate = 0;
  double max_tilt_deg = 0;  // the vehicle's largest tilt, from the start
};

TrackingResult run_tracking(const SimSettings& sim_settings, const tracker::TrackerSettings& tracker_settings,
                            const PathCase& path, const Delivery& delivery, const Vec3& start_offset = Vec3::Zero());

}  // namespace aeroact::sim
