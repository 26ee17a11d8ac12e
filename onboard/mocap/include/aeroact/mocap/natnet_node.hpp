#pragma once
// aeroact-mocap-natnet's body: the NatNet client's frames through PoseOutput (pose_output.hpp).
#include <atomic>
#include <string>

#include "aeroact/mocap/natnet_client.hpp"
#include "aeroact/mocap/pose_output.hpp"

namespace aeroact::mocap {

class NatNetNode {
 public:
  NatNetNode(NatNetSettings settings, std::vector<RigidBodyRoute> routes, transport::Node& node);
  void run(const std::atomic<bool>& stop) { client_.run(stop); }
  NatNetStats client_stats() const { return client_.stats(); }
  std::string summary() const;

 private:
  void on_frame(const ReceivedFrame& r);
  PoseOutput output_;
  NatNetClient client_;
};

}  // namespace aeroact::mocap
