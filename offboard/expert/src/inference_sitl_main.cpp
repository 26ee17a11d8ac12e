// aeroact-inference-sitl: the inference service of aeroact-inference plus the privileged SITL
// expert (the simulator's ground truth, OMPL planning), for missions flown in simulation.
#include "aeroact/expert/sitl_models.hpp"
#include "aeroact/inference/service.hpp"

int main(int argc, char** argv) {
  using namespace aeroact;
  inference::ServiceVariant variant;
  variant.program = "aeroact-inference-sitl";
  inference::register_production_models(variant.registry);
  expert::register_sitl_models(variant.registry);
  variant.extra_usage =
      R"(  --expert SCENARIO      serve the privileged SITL expert for the simulator's episode of SCENARIO
                         (same as --set inference.model.kind=expert --set expert.scenario=SCENARIO)
)";
  variant.flag = [](cli::Args& args, const std::string& a) {
    if (a != "--expert") return false;
    const std::string scenario = args.value();
    args.set("inference.model.kind=expert");
    args.set("expert.scenario=" + scenario);
    return true;
  };
  return inference::run_service(variant, argc, argv);
}
