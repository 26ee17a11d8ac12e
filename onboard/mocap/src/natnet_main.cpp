// aeroact-mocap-natnet: OptiTrack Motive's NatNet stream -> PoseStamped per rigid body.
#include "aeroact/config/config.hpp"
#include "aeroact/mocap/natnet_node.hpp"
#include "aeroact/runner/runner.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-mocap-natnet [options]

Receives OptiTrack Motive's NatNet stream (2.x to 4.1; no SDK) and publishes each rigid body of
mocap.rigid_bodies as geometry_msgs/PoseStamped on <namespace>/mocap/pose: z-up (mocap.natnet.up_axis
says Motive's), stamped with the cameras' mid-exposure time on this host's clock (Motive's clock
mapped by NatNet's echo exchange). Untracked bodies and poses with a large marker error are not
published, malformed packets are refused; all are counted in the closing summary.
Settings: mocap.natnet (server_address, transmission, ports, ...), e.g.
  aeroact-mocap-natnet --set mocap.natnet.server_address=192.168.1.10 \
      --set 'mocap.rigid_bodies=[{name: RaceQuad, namespace: drone0}]'

options:
)";

runner::Running start(const config::Config& cfg, transport::Node& node) {
  auto settings = mocap::NatNetSettings::from_config(cfg);
  auto bridge = std::make_shared<mocap::NatNetNode>(settings, mocap::rigid_body_routes_from_config(cfg), node);
  return {.keep = bridge,
          .ready = settings.server_address + " " + settings.transmission,
          .run = [bridge](const std::atomic<bool>& stop) { bridge->run(stop); },
          .summary = [bridge] { return bridge->summary(); }};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run({.name = "aeroact-mocap-natnet",
                      .node_name = "aeroact_mocap_natnet",
                      .usage = kUsage,
                      .takes_sim_time = false,
                      .start = start},
                     argc, argv);
}
