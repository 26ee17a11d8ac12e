#include "aeroact/model/registry.hpp"

#include <stdexcept>

namespace aeroact::model {

void ModelRegistry::add(const std::string& kind, const std::string& summary, ModelFactory factory) {
  if (!entries_.emplace(kind, Entry{summary, std::move(factory)}).second)
    throw std::logic_error("model kind '" + kind + "' is registered twice");
}

std::unique_ptr<ActionModel> ModelRegistry::create(const std::string& kind, const ModelSite& site) const {
  auto it = entries_.find(kind);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& k : kinds()) known += (known.empty() ? "" : " | ") + k;
    throw std::invalid_argument("config key 'inference.model.kind': '" + kind +
                                "' is not a model this program serves (" + known + ")");
  }
  return it->second.factory(site);
}

std::vector<std::string> ModelRegistry::kinds() const {
  std::vector<std::string> out;
  for (const auto& [k, _] : entries_) out.push_back(k);
  return out;
}

std::string ModelRegistry::help() const {
  std::string out;
  for (const auto& [k, e] : entries_) {
    std::string name = "  " + k;
    name.resize(std::max<size_t>(name.size() + 2, 10), ' ');
    out += name + e.summary + "\n";
  }
  return out;
}

}  // namespace aeroact::model
