#pragma once
// A typed topic: its name and its publisher's QoS, with the message type in the C++ type, so a
// node cannot publish or subscribe a topic under the wrong type or with a QoS its publisher
// does not offer. The stack's topics are declared once, in services/topics (topics.def).
#include <string>

#include "aeroact/transport/qos.hpp"

namespace aeroact::transport {

template <class T>
struct Topic {
  std::string name;  // relative to the vehicle's namespace ("estimator/state") or absolute ("/clock")
  Qos qos;           // what its publisher offers
  std::string ns;    // empty: the node's namespace; else this vehicle's (a service serving several)

  // The same topic with another history depth (a subscriber's own).
  Topic with_depth(uint32_t depth) const {
    Topic t = *this;
    t.qos.depth = depth;
    return t;
  }
  // The same topic heard best effort (a monitor that must never make its publisher resend).
  Topic best_effort() const {
    Topic t = *this;
    t.qos.reliability = Reliability::BestEffort;
    return t;
  }
  // The same topic in another vehicle's namespace.
  Topic in_namespace(std::string vehicle_ns) const {
    Topic t = *this;
    t.ns = std::move(vehicle_ns);
    return t;
  }
};

}  // namespace aeroact::transport
