#pragma once
// The inference service as a process: aeroact-inference (built-in and worker models) and
// aeroact-inference-sitl (the same, plus the privileged SITL expert) are this one body over
// different model registries.
#include <functional>
#include <string>

#include "aeroact/cli/args.hpp"
#include "aeroact/model/registry.hpp"

namespace aeroact::inference {

// hover (brake to a hover, built in) and worker (a model worker over ZeroMQ).
void register_production_models(model::ModelRegistry& registry);

struct ServiceVariant {
  std::string program = "aeroact-inference";
  model::ModelRegistry registry;
  std::string extra_usage;  // the variant's own flags, as help lines
  std::function<bool(cli::Args&, const std::string&)> flag;
};

int run_service(const ServiceVariant& variant, int argc, char** argv);

}  // namespace aeroact::inference
