#pragma once
// Command-line handling shared by every AeroAct program: the configuration and DDS flags all of
// them take, values and numbers with their errors, and the exit-code convention
// (0 success, 2 usage error, 3 configuration / DDS / input error; 1 is each program's own "no").
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "aeroact/config/config.hpp"

namespace aeroact::cli {

inline const char* kCommonHelp = R"(  --config FILE          YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE        override one configuration key (repeatable)
  --implementation NAME  fastdds | cyclonedds (default: config / AEROACT_DDS_IMPLEMENTATION)
  --domain N             DDS domain id (default: config / ROS_DOMAIN_ID)
  --network MODE         default | loopback | unicast
  --print-config         print the configuration these flags give (every key, .params sections
                         expanded) and exit
  -h, --help             this text
)";

// A comma-separated list flag's value ("1,2,5"), empty items dropped.
inline std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::string item;
  for (char c : s + ",") {
    if (c != ',') {
      item += c;
    } else if (!item.empty()) {
      out.push_back(item);
      item.clear();
    }
  }
  return out;
}

class Args {
 public:
  Args(std::string program, std::string usage, int argc, char** argv)
      : program_(std::move(program)), usage_(std::move(usage)), argc_(argc), argv_(argv) {}

  // Walks the arguments: for each one that is not common (or -h), calls handle(arg); handle
  // returns false for an unknown argument (a usage error).
  template <class Handler>
  void parse(Handler&& handle) {
    for (i_ = 1; i_ < argc_; ++i_) {
      const std::string a = argv_[i_];
      if (a == "-h" || a == "--help") {
        std::cout << usage_;
        std::exit(0);
      }
      if (a == "--config")
        config_file_ = value();
      else if (a == "--set")
        sets_.push_back(value()), user_sets_.push_back(sets_.back());
      else if (a == "--implementation")
        sets_.push_back("transport.implementation=" + value());
      else if (a == "--domain")
        sets_.push_back("transport.domain_id=" + std::to_string(static_cast<long>(number())));
      else if (a == "--network")
        sets_.push_back("transport.network=" + value());
      else if (a == "--print-config")
        print_config_ = true;
      else if (!handle(a))
        usage_error("unknown argument '" + a + "'");
    }
    if (print_config_) {
      try {
        std::cout << load().dump() << "\n";
      } catch (const std::exception& e) {
        std::cerr << program_ << ": " << e.what() << "\n";
        std::exit(3);
      }
      std::exit(0);
    }
  }
  // The value after the current flag.
  std::string value() {
    if (i_ + 1 >= argc_) usage_error(std::string(argv_[i_]) + " needs a value");
    return argv_[++i_];
  }
  double number() {
    const std::string flag = argv_[i_];
    const std::string text = value();
    try {
      size_t used = 0;
      const double x = std::stod(text, &used);
      if (used == text.size()) return x;
    } catch (const std::exception&) {
    }
    usage_error(flag + " needs a number, not '" + text + "'");
  }
  [[noreturn]] void usage_error(const std::string& message) const {
    std::cerr << program_ << ": " << message << "\n\n" << usage_;
    std::exit(2);
  }
  void set(const std::string& assignment) { sets_.push_back(assignment); }
  // Defaults, the --config file, then every --set (and DDS flag) in order.
  config::Config load() const {
    auto cfg = config_file_.empty() ? config::Config::defaults() : config::Config::load(config_file_);
    for (const auto& s : sets_) cfg.set(s);
    return cfg;
  }
  const std::string& program() const { return program_; }
  // What the user gave over the defaults: the --config file ("" none) and the --set assignments
  // in order (not the DDS flags): a tool that writes data records them with it.
  const std::string& config_file() const { return config_file_; }
  const std::vector<std::string>& user_sets() const { return user_sets_; }

 private:
  std::string program_, usage_;
  int argc_;
  char** argv_;
  int i_ = 0;
  std::string config_file_;
  bool print_config_ = false;
  std::vector<std::string> sets_, user_sets_;
};

}  // namespace aeroact::cli
