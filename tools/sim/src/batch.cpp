#include "aeroact/sim/batch.hpp"

#include "aeroact/sim/wire.hpp"
#include "aeroact/time/time.hpp"

namespace aeroact::sim {

BatchEpisode run_scripted_episode(const SimSettings& settings, const world::Episode& episode,
                                  const PilotSettings& pilot_settings, double control_tick_s) {
  Simulator sim(settings, episode);
  ScriptedPilot pilot(pilot_settings, episode.task, settings.vehicle.mass, settings.gravity);
  BatchEpisode out;
  long k = 0;
  while (!sim.finished()) {
    const int64_t stamp = tick_ns(k, control_tick_s);
    const auto odom = ground_truth_message(sim, stamp);
    const auto status = status_message(sim, stamp, 0, static_cast<uint32_t>(episode.seed));
    const RateCommand cmd = pilot.control(pilot_observation(odom, status));
    sim.command(cmd.collective_thrust_n, cmd.body_rates, cmd.arm);
    ++k;
    sim.advance_to(time::to_seconds(tick_ns(k, control_tick_s)));
  }
  out.result = sim.result();
  out.result.frequency_hz = pilot_settings.replan_hz;
  out.final_state = sim.truth();
  out.sim_time = sim.time();
  out.control_ticks = k;
  return out;
}

}  // namespace aeroact::sim
