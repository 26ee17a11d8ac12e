#pragma once
// Motive stamps each frame in ticks of its own high-resolution clock (NatNet 3.0+: camera
// mid-exposure, data received, transmit). ServerClock maps those ticks onto this host's system
// time from NatNet's echo exchange (ECHOREQUEST carries our send time, ECHORESPONSE adds the
// server's clock): offset = (t_send + t_receive) / 2 - server time, taken from the exchange with
// the smallest round trip of the recent ones (the least queuing, as NTP does). This is the clock
// offset service for a mocap PC that runs no AeroAct process.
#include <cstdint>
#include <deque>
#include <optional>

namespace aeroact::mocap {

class ServerClock {
 public:
  // `window`: exchanges the estimate is chosen from; longer than max_rtt_ns: not used.
  explicit ServerClock(uint64_t frequency_hz = 0, size_t window = 8, int64_t max_rtt_ns = 20'000'000);

  void set_frequency(uint64_t hz);
  uint64_t frequency() const { return frequency_; }
  // One echo exchange: our send and receive times (ns, system time) and the server's ticks.
  // False when it was not used (round trip negative or over max_rtt_ns, or no frequency yet).
  bool add_exchange(int64_t sent_ns, int64_t received_ns, uint64_t server_ticks);
  bool synced() const { return best_.has_value(); }
  // Server ticks as our system time (ns); nullopt until synced.
  std::optional<int64_t> to_local_ns(uint64_t ticks) const;
  // A tick interval as ns (needs only the frequency).
  int64_t ticks_to_ns(uint64_t ticks) const;
  std::optional<int64_t> offset_ns() const;  // local - server
  std::optional<int64_t> round_trip_ns() const;
  void reset();  // a new server (restart: its clock starts over)

 private:
  struct Exchange {
    int64_t offset_ns, rtt_ns;
  };
  uint64_t frequency_;
  size_t window_;
  int64_t max_rtt_ns_;
  std::deque<Exchange> recent_;
  std::optional<Exchange> best_;
};

}  // namespace aeroact::mocap
