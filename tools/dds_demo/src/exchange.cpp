#include "aeroact/dds_demo/exchange.hpp"

#include <condition_variable>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>

#include "aeroact/log/log.hpp"
#include "aeroact/msg/random_fill.hpp"

namespace aeroact::dds_demo {
namespace {

using transport::Qos;
using Clock = std::chrono::steady_clock;

template <class F>
void for_each_message_type(F&& f) {
  std::apply([&](auto... samples) { (f(samples), ...); }, msg::AllMessageTypes{});
}

template <class T>
std::string suffix_of() {
  return topic_suffix(transport::type_support<T>().name);
}

// Reliable and deep enough that a burst is never overwritten before it is echoed; transient-local
// so that a sample sent before the far reader has matched this writer is still delivered (a
// writer can see "matched" before the remote reader has discovered it).
Qos exchange_qos() {
  return {transport::Reliability::Reliable, transport::Durability::TransientLocal, 64};
}

template <class T>
void make_large(T&) {}

void make_large(sensor_msgs::msg::Image& img) {
  img.height(480);
  img.width(640);
  img.encoding("rgb8");
  img.step(640 * 3);
  img.data().resize(640 * 480 * 3);
  for (size_t i = 0; i < img.data().size(); ++i) img.data()[i] = static_cast<uint8_t>(i * 31 + 7);
}

// One type's pair of endpoints. All channels are created before any is used, so discovery of
// every endpoint runs in parallel.
class ProbeChannelBase {
 public:
  virtual ~ProbeChannelBase() = default;
  virtual bool wait_matched(Clock::time_point deadline) = 0;
  virtual TypeResult run(const ProbeOptions& o, msg::RandomSource& rng) = 0;
  virtual std::string type_name() const = 0;
};

template <class T>
class ProbeChannel : public ProbeChannelBase {
 public:
  explicit ProbeChannel(transport::Node& node) {
    const std::string suffix = suffix_of<T>();
    pub_ = node.create_publisher<T>("exchange/in/" + suffix, exchange_qos());
    sub_ = node.create_subscription<T>("exchange/out/" + suffix, exchange_qos(),
                                       [this](const T& m, const transport::SampleInfo&) {
                                         std::lock_guard lock(mutex_);
                                         returned_.push_back(m);
                                         cv_.notify_all();
                                       });
  }
  ~ProbeChannel() override { sub_.reset(); }
  std::string type_name() const override { return transport::type_support<T>().name; }

  bool wait_matched(Clock::time_point deadline) override {
    while (pub_->status().matched < 1 || sub_->status().matched < 1) {
      if (Clock::now() > deadline) {
        log::error("probe", transport::type_support<T>().name, ": no echoer matched in time");
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  TypeResult run(const ProbeOptions& o, msg::RandomSource& rng) override {
    TypeResult result;
    result.type = transport::type_support<T>().name;
    std::vector<T> sent;
    const int count = o.samples_per_type + (std::is_same_v<T, sensor_msgs::msg::Image> && o.include_large_image);
    for (int i = 0; i < count; ++i) {
      T m;
      msg::fill_random(m, rng);
      if (i == o.samples_per_type) make_large(m);
      sent.push_back(m);
      result.max_bytes = std::max(result.max_bytes, transport::serialize(m).size());
      auto t0 = Clock::now();
      pub_->publish(m);
      ++result.sent;
      std::unique_lock lock(mutex_);
      if (!cv_.wait_for(lock, o.reply_timeout, [&] { return returned_.size() > static_cast<size_t>(i); })) break;
      double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      result.max_round_trip_ms = std::max(result.max_round_trip_ms, ms);
    }
    std::lock_guard lock(mutex_);
    for (size_t i = 0; i < returned_.size() && i < sent.size(); ++i) {
      if (returned_[i] == sent[i])
        ++result.echoed;
      else
        ++result.mismatched;
    }
    return result;
  }

 private:
  std::unique_ptr<transport::Publisher<T>> pub_;
  std::unique_ptr<transport::Subscription<T>> sub_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> returned_;
};

struct EchoEndpoints {
  std::vector<std::shared_ptr<void>> keep_alive;
};

}  // namespace

std::string topic_suffix(const std::string& name) {
  std::string pkg = name.substr(0, name.find("::"));
  std::string type = name.substr(name.rfind("::") + 2);
  if (!type.empty() && type.back() == '_') type.pop_back();
  return pkg + "_" + type;
}

uint64_t run_echo(transport::Node& node, const std::atomic<bool>& stop) {
  std::atomic<uint64_t> echoed{0};
  EchoEndpoints endpoints;
  for_each_message_type([&](auto sample) {
    using T = decltype(sample);
    const std::string suffix = suffix_of<T>();
    std::shared_ptr<transport::Publisher<T>> pub = node.create_publisher<T>("exchange/out/" + suffix, exchange_qos());
    std::shared_ptr<transport::Subscription<T>> sub = node.create_subscription<T>(
        "exchange/in/" + suffix, exchange_qos(), [pub, &echoed](const T& m, const transport::SampleInfo&) {
          pub->publish(m);
          ++echoed;
        });
    endpoints.keep_alive.push_back(sub);
    endpoints.keep_alive.push_back(pub);
  });
  log::info("echo", "echoing ", std::tuple_size_v<msg::AllMessageTypes>, " message types on ",
            transport::to_string(node.implementation()), ", domain ", node.options().domain_id);
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // Subscriptions go first: their callbacks use the publishers.
  for (size_t i = 0; i < endpoints.keep_alive.size(); i += 2) endpoints.keep_alive[i].reset();
  return echoed.load();
}

std::vector<TypeResult> run_probe(transport::Node& node, const ProbeOptions& o) {
  std::vector<std::unique_ptr<ProbeChannelBase>> channels;
  for_each_message_type(
      [&](auto sample) { channels.push_back(std::make_unique<ProbeChannel<decltype(sample)>>(node)); });
  const auto deadline = Clock::now() + o.match_timeout;
  std::vector<bool> matched;
  for (auto& c : channels) matched.push_back(c->wait_matched(deadline));
  std::vector<TypeResult> results;
  msg::RandomSource rng(o.seed);
  for (size_t i = 0; i < channels.size(); ++i) {
    TypeResult unmatched;
    unmatched.type = channels[i]->type_name();
    results.push_back(matched[i] ? channels[i]->run(o, rng) : unmatched);
  }
  return results;
}

std::string format_results(const std::vector<TypeResult>& results) {
  std::ostringstream s;
  s << std::left << std::setw(46) << "type" << std::right << std::setw(6) << "sent" << std::setw(8) << "echoed"
    << std::setw(8) << "wrong" << std::setw(10) << "bytes" << std::setw(10) << "rtt ms"
    << "  result\n";
  for (const auto& r : results) {
    s << std::left << std::setw(46) << r.type << std::right << std::setw(6) << r.sent << std::setw(8) << r.echoed
      << std::setw(8) << r.mismatched << std::setw(10) << r.max_bytes << std::setw(10) << std::fixed
      << std::setprecision(2) << r.max_round_trip_ms << "  " << (r.ok() ? "ok" : "FAILED") << "\n";
  }
  return s.str();
}

}  // namespace aeroact::dds_demo
