// aeroact-bench-sim: real-time factor of the simulator's batch mode (dynamics + flight
// controller + scripted pilot, no DDS), and the camera's render + JPEG cost per frame.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

#include "aeroact/config/config.hpp"
#include "aeroact/control/config.hpp"
#include "aeroact/sim/batch.hpp"
#include "aeroact/sim/renderer.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-bench-sim [--episodes N] [--frames N]

Prints the real-time factor of batch evaluation over N search and N tracking episodes (target:
at least 50x), and render / JPEG-encode times per camera frame (p50, p99) for N frames.
)";

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  int episodes = 10, frames = 200;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--episodes" && i + 1 < argc) {
      episodes = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::max(1, std::atoi(argv[++i]));
    } else {
      std::cerr << "aeroact-bench-sim: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  const auto cfg = config::Config::defaults();
  const auto settings = sim::SimSettings::from_config(cfg);
  sim::PilotSettings pilot;
  pilot.gains = control::geometric_gains_from_config(cfg);
  const std::string root = AEROACT_SOURCE_DIR;
  for (const char* name : {"search_yellow_mat.yaml", "track_corridor.yaml"}) {
    const auto scenario = world::Scenario::load(root + "/deploy/scenarios/" + name);
    double simulated = 0;
    long steps = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int e = 0; e < episodes; ++e) {
      const auto out = sim::run_scripted_episode(settings, scenario.make_episode(e + 1), pilot, 0.01);
      simulated += out.sim_time;
      steps += static_cast<long>(out.sim_time * settings.physics_rate_hz + 0.5);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "batch " << scenario.name << ": " << episodes << " episodes, " << simulated << " s simulated in "
              << wall << " s: real-time factor " << simulated / wall << " (" << 1e9 * wall / steps
              << " ns per 1 kHz physics step incl. control at 100 Hz)\n";
  }
  const auto scenario = world::Scenario::load(root + "/deploy/scenarios/search_yellow_mat.yaml");
  const auto episode = scenario.make_episode(1);
  sim::Simulator simulator(settings, episode);
  sim::Renderer renderer(settings.camera);
  std::vector<double> render_ms, jpeg_ms;
  size_t bytes = 0;
  for (int i = 0; i < frames; ++i) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d::UnitZ()));
    const auto t0 = std::chrono::steady_clock::now();
    const auto image = renderer.render(simulator.scene(), simulator.truth().p, q);
    const auto t1 = std::chrono::steady_clock::now();
    bytes += sim::encode_jpeg(image, settings.camera.jpeg_quality).size();
    const auto t2 = std::chrono::steady_clock::now();
    render_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    jpeg_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::cout << "camera " << settings.camera.width << "x" << settings.camera.height << ": render p50 "
            << percentile(render_ms, 0.5) << " ms p99 " << percentile(render_ms, 0.99) << " ms; jpeg q"
            << settings.camera.jpeg_quality << " p50 " << percentile(jpeg_ms, 0.5) << " ms p99 "
            << percentile(jpeg_ms, 0.99) << " ms; mean " << bytes / frames << " bytes per frame\n";
  return 0;
}
