// aeroact-inference: the offboard inference service (observation history, flow-matching sampler
// with guidance, a built-in model or a model worker over ZeroMQ). No simulator code: the SITL
// expert is served by aeroact-inference-sitl.
#include "aeroact/inference/service.hpp"

int main(int argc, char** argv) {
  aeroact::inference::ServiceVariant variant;
  aeroact::inference::register_production_models(variant.registry);
  return aeroact::inference::run_service(variant, argc, argv);
}
