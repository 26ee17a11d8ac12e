#pragma once
// A chunk written by hand or dumped by a tool, as YAML:
//   start: {position: [x,y,z], velocity: [...], acceleration: [...], yaw: rad}   # world frame, ENU
//   actions: [[r, theta, psi, vx, vy, vz, ax, ay, az], ...]                      # p rows of 9
// Timing (t_data, segment duration, p) comes from the trajectory configuration.
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "aeroact/trajectory/settings.hpp"

namespace aeroact::chunk_tool {

class ChunkFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ChunkFile {
  trajectory::Anchor start;
  std::vector<float> rows;  // p x 9, the ActionChunk wire layout
};

// Throws ChunkFileError naming the key, row and column of anything missing or malformed.
ChunkFile parse_chunk_yaml(const std::string& text, const std::string& origin);
// A valid example: a gentle climbing left turn, labelled from an analytic trajectory.
ChunkFile example_chunk(const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw);
std::string to_yaml(const ChunkFile& chunk);

// CSV header and one row per sample from t0 to t1 (seconds after t_obs) every dt: kinematics,
// yaw, and the flat-state attitude (quaternion w,x,y,z), collective acceleration and body rates.
void write_reference_csv(std::ostream& out, const trajectory::ChunkReference& reference, double t0, double t1,
                         double dt, double gravity);

}  // namespace aeroact::chunk_tool
