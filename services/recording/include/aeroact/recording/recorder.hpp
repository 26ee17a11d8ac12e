#pragma once
// Records DDS topics to MCAP as they come off the wire: CDR payloads untouched, the IDL of each
// type embedded as its schema, log_time = when the recorder took the sample (its system clock),
// publish_time = the sample's DDS source timestamp. Topics that have no publisher yet are
// subscribed all the same and start recording when one appears.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "aeroact/recording/catalog.hpp"
#include "aeroact/recording/mcap.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::recording {

struct TopicCounts {
  std::string topic;  // the ROS name as recorded ("/drone0/estimator/state")
  uint64_t messages = 0, bytes = 0;
};

class Recorder {
 public:
  // Topics relative to the node's namespace, or absolute ("/drone1/..."); throws
  // std::invalid_argument naming a topic whose type we do not know.
  Recorder(transport::Node& node, McapWriter& writer, const std::vector<CatalogTopic>& topics);
  ~Recorder();  // unsubscribes; the writer is closed by its owner
  std::vector<TopicCounts> counts() const;
  uint64_t messages() const { return messages_.load(); }

 private:
  struct Channel {
    uint16_t id = 0;
    uint32_t sequence = 0;
    TopicCounts counts;
    std::unique_ptr<transport::RawSubscription> sub;
  };
  void on_sample(Channel& ch, const transport::RawSample& sample);

  McapWriter& writer_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::atomic<uint64_t> messages_{0};
};

// "name" of the catalog, or "topic:Type[:qos]" for anything else of ours (qos default sensor).
CatalogTopic parse_topic_spec(const std::string& spec, const std::vector<CatalogTopic>& catalog);

}  // namespace aeroact::recording
