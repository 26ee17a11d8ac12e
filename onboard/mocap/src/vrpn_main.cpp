// aeroact-mocap-vrpn: VRPN trackers (Vicon Tracker, Motive) -> PoseStamped per rigid body.
#include <set>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/mocap/pose_output.hpp"
#include "aeroact/mocap/vrpn_client.hpp"
#include "aeroact/runner/runner.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-mocap-vrpn [options]

Connects to a VRPN server over TCP (Vicon Tracker, OptiTrack Motive; no SDK) and publishes each
tracker of mocap.rigid_bodies (by name) as geometry_msgs/PoseStamped on <namespace>/mocap/pose,
z-up, stamped with the capture time on this host's clock (mocap.vrpn.time_source). Reconnects
when the server goes away. Settings: mocap.vrpn, e.g.
  aeroact-mocap-vrpn --set mocap.vrpn.server=192.168.1.10 \
      --set 'mocap.rigid_bodies=[{name: RaceQuad, namespace: drone0}]'

options:
)";

struct Bridge {
  mocap::VrpnSettings settings;
  mocap::PoseOutput output;
  mocap::VrpnClient client;
  Bridge(mocap::VrpnSettings s, std::vector<mocap::RigidBodyRoute> routes, transport::Node& node)
      : settings(s),
        output(routes, mocap::parse_up_axis(s.up_axis), s.frame_id, 1e9, node),
        client(s, names(routes), [this](const mocap::VrpnReport& r) { on_report(r); }) {}
  static std::set<std::string> names(const std::vector<mocap::RigidBodyRoute>& routes) {
    std::set<std::string> out;
    for (const auto& r : routes) {
      if (r.name.empty()) throw config::ConfigError("mocap.rigid_bodies: VRPN trackers go by name, not id");
      out.insert(r.name);
    }
    return out;
  }
  void on_report(const mocap::VrpnReport& r) {
    mocap::BodyPose p;
    p.name = r.tracker;
    p.capture_ns = r.capture_ns;
    p.arrival_ns = r.arrival_ns;
    p.position = Eigen::Vector3d(r.pose.position[0], r.pose.position[1], r.pose.position[2]);
    p.orientation =
        Eigen::Quaterniond(r.pose.orientation[3], r.pose.orientation[0], r.pose.orientation[1], r.pose.orientation[2]);
    output.publish(p);
  }
  std::string summary() const {
    const auto s = client.stats();
    std::ostringstream out;
    out << "reports " << s.reports << " over " << s.connections << " connections, refused " << s.refused
        << ", protocol errors " << s.protocol_errors << output.summary();
    return out.str();
  }
};

runner::Running start(const config::Config& cfg, transport::Node& node) {
  auto bridge =
      std::make_shared<Bridge>(mocap::VrpnSettings::from_config(cfg), mocap::rigid_body_routes_from_config(cfg), node);
  return {.keep = bridge,
          .ready = bridge->settings.server + ":" + std::to_string(bridge->settings.port),
          .run = [bridge](const std::atomic<bool>& stop) { bridge->client.run(stop); },
          .summary = [bridge] { return bridge->summary(); }};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run({.name = "aeroact-mocap-vrpn",
                      .node_name = "aeroact_mocap_vrpn",
                      .usage = kUsage,
                      .takes_sim_time = false,
                      .start = start},
                     argc, argv);
}
