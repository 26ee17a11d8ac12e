#include "aeroact/expert/sitl_models.hpp"

#include "aeroact/config/config.hpp"
#include "aeroact/expert/expert.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::expert {
namespace {

// The expert with the subscriptions that feed it (dropped before the model they call).
class FedExpert : public ExpertModel {
 public:
  FedExpert(ExpertSettings settings, const model::ModelSite& site) : ExpertModel(std::move(settings)) {
    if (!site.node) throw model::ModelError("the SITL expert needs a DDS node (its feed is sim/status)");
    for (const auto& v : site.vehicles) {
      const uint32_t id = v.id;
      feeds_.push_back(site.node->create_subscription(
          topics::kSimStatus.in_namespace(v.ns),
          [this, id](const aeroact_msgs::msg::SimStatus& m, const transport::SampleInfo&) {
            on_truth(id, time::to_ns(m.header().stamp()), EpisodeTruth{m.scenario(), m.seed(), m.episode_time_s()});
          }));
      // Where each vehicle is: a fleet's plans keep clear of the others.
      position_feeds_.push_back(
          site.node->create_subscription(topics::kGroundTruth.in_namespace(v.ns).with_depth(1),
                                         [this, id](const nav_msgs::msg::Odometry& m, const transport::SampleInfo&) {
                                           const auto& p = m.pose().pose().position();
                                           const trajectory::Vec3 position(p.x(), p.y(), p.z());
                                           if (position.allFinite()) on_position(id, position);
                                         }));
    }
  }
  ~FedExpert() override {
    feeds_.clear();
    position_feeds_.clear();
  }

 private:
  std::vector<std::unique_ptr<transport::Subscription<aeroact_msgs::msg::SimStatus>>> feeds_;
  std::vector<std::unique_ptr<transport::Subscription<nav_msgs::msg::Odometry>>> position_feeds_;
};

}  // namespace

void register_sitl_models(model::ModelRegistry& registry) {
  registry.add("expert", "the privileged SITL expert for the simulator's episode of expert.scenario",
               [](const model::ModelSite& site) -> std::unique_ptr<model::ActionModel> {
                 return std::make_unique<FedExpert>(ExpertSettings::from_config(site.cfg), site);
               });
}

}  // namespace aeroact::expert
