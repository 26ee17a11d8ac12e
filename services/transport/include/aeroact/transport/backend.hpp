#pragma once
// The vendor boundary. A backend moves CDR payloads between DDS endpoints and reports endpoint
// events; it knows nothing of message types beyond TypeSupport, so adding a message never
// touches a backend.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "aeroact/transport/cdr.hpp"
#include "aeroact/transport/options.hpp"
#include "aeroact/transport/qos.hpp"

namespace aeroact::transport {

struct SampleInfo {
  int64_t source_timestamp_ns = 0;  // writer's clock (DDS source timestamp)
  int64_t reception_timestamp_ns = 0;
  std::array<uint8_t, 16> writer_guid{};
};

struct RawSample {
  Bytes cdr;
  SampleInfo info;
};

// Called from the vendor's threads; handlers must be quick and thread-safe.
struct EndpointEvents {
  std::function<void()> on_data;                // reader: samples can be taken
  std::function<void(int matched)> on_matched;  // total currently matched
  std::function<void(const std::string& policy)> on_incompatible_qos;
};

class RawWriter {
 public:
  virtual ~RawWriter() = default;
  // Sends one CDR payload (encapsulation header included). False if the vendor refused it.
  // source_timestamp_ns > 0 stamps the sample with that time (the publisher's own clock, e.g.
  // simulation time, or a replayed original); 0: the vendor stamps it with the wall clock.
  virtual bool write(std::span<const uint8_t> cdr, int64_t source_timestamp_ns = 0) = 0;
  virtual int matched() const = 0;
  // Blocks until every matched reader acknowledged what was written (reliable writers), at most
  // `timeout`; false if some did not. A process that exits right after writing calls it, or
  // samples still waiting for a resend are lost with it.
  virtual bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) = 0;
};

class RawReader {
 public:
  virtual ~RawReader() = default;
  // Takes the oldest sample, if any. Dispose/unregister notifications are skipped.
  virtual bool take(RawSample& out) = 0;
  virtual int matched() const = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual Implementation implementation() const = 0;
  virtual std::unique_ptr<RawWriter> create_writer(const std::string& topic, const TypeSupport& type, const Qos& qos,
                                                   EndpointEvents events) = 0;
  virtual std::unique_ptr<RawReader> create_reader(const std::string& topic, const TypeSupport& type, const Qos& qos,
                                                   EndpointEvents events) = 0;
};

std::unique_ptr<Backend> make_fastdds_backend(const NodeOptions& options);
std::unique_ptr<Backend> make_cyclonedds_backend(const NodeOptions& options);

// The Cyclone XML a node with `options` lays over CYCLONEDDS_URI when its network mode is not
// Default (also handed to Cyclone's own tools, e.g. ddsperf, so they join the same network).
std::string cyclonedds_network_xml(const NodeOptions& options);

}  // namespace aeroact::transport
