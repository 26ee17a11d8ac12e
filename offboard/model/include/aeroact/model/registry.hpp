#pragma once
// Which models a service can serve: inference.model.kind -> a factory. The production service
// (aeroact-inference) registers the built-in and worker models; the SITL variant
// (aeroact-inference-sitl) adds the privileged expert from its own package, so the production
// binary carries no simulator code. A factory gets the configuration and the service's DDS node
// (a model that needs its own subscriptions, e.g. the expert's ground truth, makes them there).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "aeroact/model/model.hpp"

namespace aeroact::config {
class Config;
}
namespace aeroact::transport {
class Node;
}

namespace aeroact::model {

// A vehicle the service serves: its id and ROS namespace.
struct ServedVehicle {
  uint32_t id = 0;
  std::string ns;
};

struct ModelSite {
  const config::Config& cfg;
  transport::Node* node = nullptr;  // null: no DDS (a batch evaluation in one process)
  std::vector<ServedVehicle> vehicles;
};

using ModelFactory = std::function<std::unique_ptr<ActionModel>(const ModelSite&)>;

class ModelRegistry {
 public:
  // `summary` is the one line --help shows. A kind registered twice is a programming error
  // (std::logic_error).
  void add(const std::string& kind, const std::string& summary, ModelFactory factory);
  // Builds a model of `kind`; an unknown kind throws std::invalid_argument naming the kinds
  // this program has.
  std::unique_ptr<ActionModel> create(const std::string& kind, const ModelSite& site) const;
  std::vector<std::string> kinds() const;
  std::string help() const;  // "  kind  summary" lines

 private:
  struct Entry {
    std::string summary;
    ModelFactory factory;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace aeroact::model
