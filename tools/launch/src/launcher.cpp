#include "aeroact/launch/launcher.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

namespace aeroact::launch {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string substitute(const std::string& text, const std::map<std::string, std::string>& vars,
                       const std::string& where) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    const size_t open = text.find("${", i);
    if (open == std::string::npos) {
      out += text.substr(i);
      break;
    }
    const size_t close = text.find('}', open);
    if (close == std::string::npos) throw LaunchError(where + ": unterminated ${ in '" + text + "'");
    const std::string key = text.substr(open + 2, close - open - 2);
    const auto it = vars.find(key);
    if (it == vars.end()) throw LaunchError(where + ": unknown variable ${" + key + "}");
    out += text.substr(i, open - i) + it->second;
    i = close + 1;
  }
  return out;
}

// TEXT's whitespace-separated words (none when it is empty).
std::vector<std::string> words_of(const std::string& text) {
  std::stringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

void allow(const YAML::Node& node, const std::vector<std::string>& keys, const std::string& where) {
  for (const auto& kv : node) {
    const auto k = kv.first.as<std::string>();
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) throw LaunchError(where + ": unknown key '" + k + "'");
  }
}

std::string now_text() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::ostringstream s;
  s << std::put_time(std::localtime(&t), "%H:%M:%S");
  return s.str();
}

}  // namespace

LaunchFile LaunchFile::parse(const std::string& text, const std::string& origin,
                             const std::map<std::string, std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw LaunchError(origin + ": not YAML: " + e.what());
  }
  if (!root.IsMap()) throw LaunchError(origin + ": expected a mapping with name and processes");
  allow(root, {"name", "log_dir", "variables", "environment", "processes"}, origin);
  LaunchFile f;
  auto req = [&](const YAML::Node& n, const std::string& key, const std::string& where) {
    if (!n[key]) throw LaunchError(where + ": missing key '" + key + "'");
    try {
      return n[key].as<std::string>();
    } catch (const YAML::Exception&) {
      throw LaunchError(where + ": key '" + key + "' must be a string");
    }
  };
  f.name = req(root, "name", origin);
  std::map<std::string, std::string> declared;
  if (root["variables"])
    for (const auto& kv : root["variables"]) declared[kv.first.as<std::string>()] = kv.second.as<std::string>();
  for (const auto& [k, v] : overrides) {
    if (!declared.count(k)) throw LaunchError(origin + ": --var " + k + ": the file declares no variable '" + k + "'");
    declared[k] = v;
  }
  f.log_dir = root["log_dir"] ? substitute(root["log_dir"].as<std::string>(), declared, origin + ": log_dir") : "";
  if (f.log_dir.empty()) f.log_dir = "build/launch/" + f.name;
  if (root["environment"])
    for (const auto& kv : root["environment"])
      f.environment[kv.first.as<std::string>()] =
          substitute(kv.second.as<std::string>(), declared, origin + ": environment");
  if (!root["processes"] || !root["processes"].IsSequence() || root["processes"].size() == 0)
    throw LaunchError(origin + ": key 'processes' must list at least one process");
  for (size_t i = 0; i < root["processes"].size(); ++i) {
    const auto p = root["processes"][i];
    const std::string where = origin + ": processes[" + std::to_string(i) + "]";
    if (!p.IsMap()) throw LaunchError(where + ": expected a mapping");
    allow(p,
          {"name", "group", "program", "args", "implementation", "config", "on_exit", "max_restarts", "ready_text",
           "ready_timeout_s", "start_delay_s", "stop_timeout_s", "enabled", "for_each"},
          where);
    auto add = [&](const std::map<std::string, std::string>& vars) {
      ProcessSpec s;
      s.name = substitute(req(p, "name", where), vars, where + ".name");
      for (const auto& other : f.processes)
        if (other.name == s.name) throw LaunchError(where + ": name '" + s.name + "' used twice");
      s.group = p["group"] ? p["group"].as<std::string>() : "default";
      s.program = substitute(req(p, "program", where), vars, where + ".program");
      if (p["args"])
        for (const auto& a : p["args"]) {
          if (a.IsMap() && a["each"]) {
            // {each: WORDS, args: [...]}: the args once per word, ${each} the word (e.g.
            // --namespace ${each} for every vehicle of a fleet).
            if (a.size() != 2 || !a["args"] || !a["args"].IsSequence())
              throw LaunchError(where + ".args: an {each: WORDS, args: [...]} item needs exactly those two keys");
            for (const auto& w : words_of(substitute(a["each"].as<std::string>(), vars, where + ".args"))) {
              auto with_word = vars;
              with_word["each"] = w;
              for (const auto& item : a["args"])
                s.args.push_back(substitute(item.as<std::string>(), with_word, where + ".args"));
            }
          } else if (a.IsMap()) {
            // {split: TEXT}: TEXT's whitespace-separated words, none when it is empty.
            if (!a["split"] || a.size() != 1)
              throw LaunchError(where + ".args: a mapping item must be {split: TEXT} or {each: WORDS, args: [...]}");
            for (const auto& w : words_of(substitute(a["split"].as<std::string>(), vars, where + ".args")))
              s.args.push_back(w);
          } else {
            s.args.push_back(substitute(a.as<std::string>(), vars, where + ".args"));
          }
        }
      if (p["implementation"]) {
        s.implementation = p["implementation"].as<std::string>();
        if (s.implementation != "fastdds" && s.implementation != "cyclonedds")
          throw LaunchError(where + ".implementation: '" + s.implementation + "' is not fastdds | cyclonedds");
      }
      if (p["config"])
        for (const auto& c : p["config"]) s.configs.push_back(substitute(c.as<std::string>(), vars, where + ".config"));
      if (p["on_exit"]) {
        const auto v = substitute(p["on_exit"].as<std::string>(), vars, where + ".on_exit");
        if (v == "stop_all")
          s.on_exit = OnExit::StopAll;
        else if (v == "restart")
          s.on_exit = OnExit::Restart;
        else if (v == "stop_on_failure")
          s.on_exit = OnExit::StopOnFailure;
        else if (v == "ignore")
          s.on_exit = OnExit::Ignore;
        else if (v == "stop_all_after_last")
          s.on_exit = OnExit::StopAllAfterLast;
        else
          throw LaunchError(where + ".on_exit: '" + v +
                            "' is not stop_all | restart | stop_on_failure | ignore | stop_all_after_last");
      }
      // Numbers, or a variable that holds one ("${safety_stop_timeout}").
      auto number = [&](const char* key, double& out) {
        if (!p[key]) return;
        const std::string value = substitute(p[key].as<std::string>(), vars, where + "." + key);
        size_t used = 0;
        try {
          out = std::stod(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size())
          throw LaunchError(where + "." + key + ": '" + value + "' is not a number");
      };
      double max_restarts = s.max_restarts;
      number("max_restarts", max_restarts);
      s.max_restarts = static_cast<int>(max_restarts);
      number("ready_timeout_s", s.ready_timeout_s);
      number("start_delay_s", s.start_delay_s);
      number("stop_timeout_s", s.stop_timeout_s);
      if (!(s.stop_timeout_s > 0)) throw LaunchError(where + ".stop_timeout_s: must be above 0");
      if (p["ready_text"]) s.ready_text = p["ready_text"].as<std::string>();
      // enabled: "${var}" leaves a process out of a variant (checked like the others first).
      if (p["enabled"]) {
        const auto v = substitute(p["enabled"].as<std::string>(), vars, where + ".enabled");
        if (v != "true" && v != "false") throw LaunchError(where + ".enabled: '" + v + "' is not true | false");
        if (v == "false") return;
      }
      f.processes.push_back(std::move(s));
    };
    if (!p["for_each"]) {
      add(declared);
      continue;
    }
    // for_each: "WORDS": one process per word, ${each} the word and ${index} its position (0, 1,
    // ...) in this entry's keys, e.g. one tracker per vehicle of a fleet.
    const auto items = words_of(substitute(p["for_each"].as<std::string>(), declared, where + ".for_each"));
    if (items.empty()) throw LaunchError(where + ".for_each: names nothing to start");
    for (size_t index = 0; index < items.size(); ++index) {
      auto each = declared;
      each["each"] = items[index];
      each["index"] = std::to_string(index);
      add(each);
    }
  }
  return f;
}

LaunchFile LaunchFile::only_groups(const std::vector<std::string>& groups) const {
  if (groups.empty()) return *this;
  std::set<std::string> have;
  for (const auto& p : processes) have.insert(p.group);
  for (const auto& g : groups)
    if (!have.count(g)) {
      std::string list;
      for (const auto& h : have) list += (list.empty() ? "" : ", ") + h;
      throw LaunchError(name + ": no process in group '" + g + "' (its groups: " + list + ")");
    }
  LaunchFile out = *this;
  out.processes.clear();
  for (const auto& p : processes)
    if (std::find(groups.begin(), groups.end(), p.group) != groups.end()) out.processes.push_back(p);
  return out;
}

LaunchFile LaunchFile::load(const std::string& path, const std::map<std::string, std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw LaunchError(path + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path, overrides);
}

struct Launcher::Running {
  ProcessSpec spec;
  std::unique_ptr<process::ChildProcess> child;
  std::string log;
  std::string state = "waiting";
  int restarts = 0;
  std::optional<int> exit_code;
  bool ended = false;  // on its own, finally (no restart pending)
};

Launcher::Launcher(LaunchFile file, std::vector<std::string> program_dirs)
    : file_(std::move(file)), program_dirs_(std::move(program_dirs)) {
  fs::create_directories(file_.log_dir);
  for (const auto& s : file_.processes) {
    auto r = std::make_unique<Running>();
    r->spec = s;
    r->log = (fs::path(file_.log_dir) / (s.name + ".log")).string();
    procs_.push_back(std::move(r));
  }
  for (const auto& r : procs_) (void)resolve(r->spec.program);  // refuse unknown programs before starting any
}

Launcher::~Launcher() {
  stop_all("launcher exits");
}

std::string Launcher::resolve(const std::string& program) const {
  return find_program(program, program_dirs_);
}

std::string find_program(const std::string& program, const std::vector<std::string>& program_dirs) {
  if (program.find('/') != std::string::npos) {
    if (access(program.c_str(), X_OK) != 0) throw LaunchError("program '" + program + "' is not an executable file");
    return program;
  }
  for (const auto& dir : program_dirs) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (it->is_directory() && (it->path().filename() == "CMakeFiles" || it.depth() > 3)) {
        it.disable_recursion_pending();
        continue;
      }
      if (it->path().filename() == program && it->is_regular_file() && access(it->path().c_str(), X_OK) == 0)
        return it->path().string();
    }
  }
  if (const char* path = std::getenv("PATH")) {
    std::stringstream dirs(path);
    std::string d;
    while (std::getline(dirs, d, ':'))
      if (!d.empty() && access((fs::path(d) / program).c_str(), X_OK) == 0) return (fs::path(d) / program).string();
  }
  throw LaunchError("program '" + program + "' not found in the build tree or PATH");
}

void Launcher::start(Running& r) {
  std::vector<std::string> argv = wrapper_;
  argv.push_back(resolve(r.spec.program));
  for (const auto& c : r.spec.configs) argv.insert(argv.end(), {"--config", c});
  if (!r.spec.implementation.empty()) argv.insert(argv.end(), {"--implementation", r.spec.implementation});
  argv.insert(argv.end(), r.spec.args.begin(), r.spec.args.end());
  if (r.restarts > 0 && fs::exists(r.log))  // keep the log of the run that ended
    fs::rename(r.log, r.log + "." + std::to_string(r.restarts));
  r.child = std::make_unique<process::ChildProcess>(argv, file_.environment, r.log);
  r.state = "running";
  r.exit_code.reset();
  std::cout << now_text() << " launch: started " << r.spec.name << " [" << r.spec.group << "] pid " << r.child->pid()
            << (r.restarts ? " (restart " + std::to_string(r.restarts) + ")" : "") << ", log " << r.log << std::endl;
}

void Launcher::stop_all(const std::string& why) {
  bool any = false;
  for (auto it = procs_.rbegin(); it != procs_.rend(); ++it) {  // reverse start order
    auto& r = **it;
    if (r.child && r.child->running()) {
      if (!any) std::cout << now_text() << " launch: stopping everything (" << why << ")" << std::endl;
      any = true;
      r.exit_code = r.child->stop(std::chrono::milliseconds(static_cast<int64_t>(r.spec.stop_timeout_s * 1000)));
      r.state = "stopped";
    }
  }
  write_status();
}

LaunchResult Launcher::run(const std::atomic<bool>& stop) {
  LaunchResult result;
  try {
    for (auto& rp : procs_) {
      auto& r = *rp;
      if (stop) break;
      if (r.spec.start_delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(r.spec.start_delay_s));
      start(r);
      write_status();
      if (!r.spec.ready_text.empty()) {
        const auto deadline = Clock::now() + std::chrono::duration<double>(r.spec.ready_timeout_s);
        bool ready = false;
        while (!stop && Clock::now() < deadline && r.child->running()) {
          std::ifstream in(r.log);
          std::stringstream s;
          s << in.rdbuf();
          if ((ready = s.str().find(r.spec.ready_text) != std::string::npos)) break;
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        if (!ready && !stop) {
          result = {1, r.spec.name + " did not print '" + r.spec.ready_text + "' within " +
                           std::to_string(r.spec.ready_timeout_s) + " s (see " + r.log + ")"};
          stop_all(result.reason);
          return result;
        }
      }
    }
  } catch (const std::exception& e) {
    result = {1, std::string("cannot start: ") + e.what()};
    stop_all(result.reason);
    return result;
  }
  auto last_status = Clock::now();
  while (!stop) {
    bool all_ended = true;
    for (auto& rp : procs_) {
      auto& r = *rp;
      if (r.ended) continue;
      if (r.child->running()) {
        all_ended = false;
        continue;
      }
      const int code = r.child->wait(std::chrono::milliseconds(0)).value_or(-1);
      r.exit_code = code;
      r.state = "exited " + std::to_string(code);
      std::cout << now_text() << " launch: " << r.spec.name << " exited with " << code << std::endl;
      if (r.spec.on_exit == OnExit::Restart && r.restarts < r.spec.max_restarts) {
        ++r.restarts;
        start(r);
        all_ended = false;
        continue;
      }
      r.ended = true;
      if (code != 0 && result.exit_code == 0) result = {1, r.spec.name + " exited with " + std::to_string(code)};
      if (r.spec.on_exit == OnExit::Restart) {
        result = {1, r.spec.name + " kept failing (" + std::to_string(r.restarts) + " restarts)"};
        r.state = "failed";
        stop_all(result.reason);
        return result;
      }
      const bool last_of_its_kind =
          r.spec.on_exit == OnExit::StopAllAfterLast && std::all_of(procs_.begin(), procs_.end(), [](const auto& q) {
            return q->spec.on_exit != OnExit::StopAllAfterLast || q->ended;
          });
      if (r.spec.on_exit == OnExit::StopAll || (r.spec.on_exit == OnExit::StopOnFailure && code != 0) ||
          last_of_its_kind) {
        if (result.reason.empty()) result.reason = r.spec.name + " ended";
        stop_all(r.spec.name + " ended with " + std::to_string(code));
        return result;
      }
    }
    if (all_ended) {
      if (result.reason.empty()) result.reason = "every process ended";
      break;
    }
    if (Clock::now() - last_status > std::chrono::seconds(1)) {
      write_status();
      last_status = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (stop) result = {0, "stopped by signal"};
  stop_all(result.reason);
  return result;
}

std::vector<ProcessStatus> Launcher::status() const {
  std::vector<ProcessStatus> out;
  for (const auto& rp : procs_) {
    const auto& r = *rp;
    ProcessStatus s;
    s.name = r.spec.name, s.group = r.spec.group, s.state = r.state, s.restarts = r.restarts;
    s.pid = r.child ? r.child->pid() : -1;
    s.exit_code = r.exit_code;
    s.log = r.log;
    out.push_back(s);
  }
  return out;
}

std::string format_status(const std::vector<ProcessStatus>& status) {
  std::ostringstream s;
  s << std::left << std::setw(14) << "process" << std::setw(10) << "group" << std::setw(9) << "pid" << std::setw(12)
    << "state" << std::setw(9) << "restarts"
    << "log\n";
  for (const auto& p : status)  // a name as long as its column still ends with a space
    s << std::left << std::setw(13) << p.name << ' ' << std::setw(10) << p.group << std::setw(9)
      << (p.pid > 0 ? std::to_string(p.pid) : "-") << std::setw(12) << p.state << std::setw(9) << p.restarts << p.log
      << "\n";
  return s.str();
}

std::vector<ProcessStatus> read_status(const std::string& status_file) {
  std::vector<ProcessStatus> out;
  std::ifstream in(status_file);
  std::string line;
  std::getline(in, line);  // "launch NAME at TIME"
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    // name group pid state... restarts log: the state may be two words ("exited 3").
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (w.size() < 6) continue;
    ProcessStatus p;
    p.name = w[0], p.group = w[1];
    p.pid = w[2] == "-" ? -1 : std::atoi(w[2].c_str());
    for (size_t i = 3; i + 2 < w.size(); ++i) p.state += (i > 3 ? " " : "") + w[i];
    p.restarts = std::atoi(w[w.size() - 2].c_str());
    p.log = w.back();
    out.push_back(std::move(p));
  }
  return out;
}

void Launcher::write_status() const {
  const auto path = fs::path(file_.log_dir) / "status.txt";
  std::ofstream(path.string() + ".tmp") << "launch " << file_.name << " at " << now_text() << "\n"
                                        << format_status(status());
  std::error_code ec;
  fs::rename(path.string() + ".tmp", path, ec);
}

}  // namespace aeroact::launch
