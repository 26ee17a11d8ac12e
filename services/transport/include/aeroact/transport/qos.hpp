#pragma once
// QoS profiles. Every field is always set explicitly on both vendors: their defaults differ
// (a Fast DDS writer defaults to reliable + transient-local, Cyclone follows the DDS spec).
#include <cstdint>
#include <string>

namespace aeroact::transport {

enum class Reliability { BestEffort, Reliable };
enum class Durability { Volatile, TransientLocal };

struct Qos {
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  uint32_t depth = 10;  // keep-last history depth

  // Sensor streams (camera, IMU, mocap): newest sample wins, nothing is resent.
  static Qos sensor(uint32_t depth = 5) { return {Reliability::BestEffort, Durability::Volatile, depth}; }
  // Commands, chunks, status: delivered in order, resent on loss.
  static Qos control(uint32_t depth = 10) { return {Reliability::Reliable, Durability::Volatile, depth}; }
  // State a late joiner must see (flight mode, instruction): the last `depth` samples are kept.
  static Qos latched(uint32_t depth = 1) { return {Reliability::Reliable, Durability::TransientLocal, depth}; }

  std::string describe() const;
};

// Name of a DDS QoS policy id (the numbering of the DDS spec, used by both vendors).
std::string qos_policy_name(uint32_t policy_id);

}  // namespace aeroact::transport
