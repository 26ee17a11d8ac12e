#pragma once
// Two hosts on one machine for the tests: a pair of network namespaces made by the test (named
// with its pid, so parallel runs never share one), joined by a veth pair with multicast off (as
// on WiFi), each end with its own address; removed again when the object goes. Nothing leaves
// them: the namespaces have no other interface. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN).
// The link can be impaired as WiFi is (impair(): delay with jitter and loss, each direction on
// the receiving end's INPUT: tools/impair's NFQUEUE program and an iptables statistic drop) and
// cut (cut(): iptables DROP on both ends).
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "aeroact/process/child_process.hpp"

namespace aeroact::test {

class NamespacePair {
 public:
  struct Host {
    std::string ns, address;
  };

  NamespacePair() {
    const std::string id = std::to_string(::getpid());
    a_ = {"aeroact-a-" + id, "10.77.0.1"};
    b_ = {"aeroact-b-" + id, "10.77.0.2"};
    va_ = "aa" + id, vb_ = "ab" + id;  // veth names: at most 15 characters
    const std::string &va = va_, &vb = vb_;
    ok_ = ip({"netns", "add", a_.ns}) && ip({"netns", "add", b_.ns}) &&
          ip({"link", "add", va, "type", "veth", "peer", "name", vb}) && ip({"link", "set", va, "netns", a_.ns}) &&
          ip({"link", "set", vb, "netns", b_.ns}) && ip({"-n", a_.ns, "addr", "add", a_.address + "/24", "dev", va}) &&
          ip({"-n", b_.ns, "addr", "add", b_.address + "/24", "dev", vb}) &&
          ip({"-n", a_.ns, "link", "set", va, "multicast", "off", "up"}) &&
          ip({"-n", b_.ns, "link", "set", vb, "multicast", "off", "up"}) &&
          ip({"-n", a_.ns, "link", "set", "lo", "up"}) && ip({"-n", b_.ns, "link", "set", "lo", "up"});
  }
  ~NamespacePair() {
    impairers_.clear();           // stopped first: their queues are in the namespaces
    ip({"netns", "del", a_.ns});  // takes its veth end, and so the pair, with it
    ip({"netns", "del", b_.ns});
  }
  NamespacePair(const NamespacePair&) = delete;
  NamespacePair& operator=(const NamespacePair&) = delete;

  bool ok() const { return ok_; }  // false: not root, or no netns support (the test says so)
  const Host& a() const { return a_; }
  const Host& b() const { return b_; }
  // Bytes `host`'s end of the link has received (its sysfs, as the namespace sees it).
  uint64_t received_bytes(const Host& host) const {
    const std::string out = "/tmp/aeroact-netns-rx-" + std::to_string(::getpid());
    process::ChildProcess p(
        {"/usr/sbin/ip", "netns", "exec", host.ns, "cat", "/sys/class/net/" + veth(host) + "/statistics/rx_bytes"}, {},
        out);
    if (p.wait(std::chrono::seconds(10)).value_or(-1) != 0) return 0;
    std::ifstream in(out);
    uint64_t n = 0;
    in >> n;
    std::remove(out.c_str());
    return n;
  }
  struct Impairment {
    double delay_ms = 0;  // one way, each direction
    double jitter = 0.3;  // +- fraction of the delay, uniform
    double loss = 0;      // probability a datagram is dropped, each direction
  };
  // Impairs both directions alike: on each end's INPUT from the veth, the loss rule, then the
  // NFQUEUE to `program` (aeroact-link-impair) running in that namespace, its log in `log_dir`.
  // False (and the reason in error()) when a step failed.
  bool impair(const Impairment& imp, const std::string& program, const std::filesystem::path& log_dir) {
    int queue_number = ::getpid() % 30000 * 2;  // one per side, apart from parallel tests
    for (const Host* h : {&a_, &b_}) {
      const std::string queue = std::to_string(queue_number++);
      const std::string log = (log_dir / ("impair-" + h->ns + ".log")).string();
      std::ostringstream delay, jitter, loss;
      delay << imp.delay_ms;
      jitter << imp.jitter;
      loss << imp.loss;
      impairers_.push_back(std::make_unique<process::ChildProcess>(
          inside(*h, {program, "--queue", queue, "--delay-ms", delay.str(), "--jitter", jitter.str(), "--seed", queue}),
          std::map<std::string, std::string>{}, log));
      if (!process::wait_for_text(log, "ready", std::chrono::seconds(10))) return fail("no ready line in " + log);
      if (imp.loss > 0 && !iptables(*h, {"-A", "INPUT", "-i", veth(*h), "-m", "statistic", "--mode", "random",
                                         "--probability", loss.str(), "-j", "DROP"}))
        return fail("the loss rule in " + h->ns);
      if (!iptables(*h, {"-A", "INPUT", "-i", veth(*h), "-j", "NFQUEUE", "--queue-num", queue}))
        return fail("the NFQUEUE rule in " + h->ns);
    }
    return true;
  }
  // Cuts the link (everything arriving on either end dropped, before any other rule) or mends it.
  bool cut(bool on) {
    for (const Host* h : {&a_, &b_})
      if (!iptables(*h, on ? std::vector<std::string>{"-I", "INPUT", "1", "-i", veth(*h), "-j", "DROP"}
                           : std::vector<std::string>{"-D", "INPUT", "-i", veth(*h), "-j", "DROP"}))
        return fail(std::string(on ? "cutting" : "mending") + " the link in " + h->ns);
    return true;
  }
  // Stops the impairment programs (their closing lines, the holds they gave, are in their logs).
  void stop_impairment() {
    for (auto& p : impairers_) p->stop(std::chrono::seconds(5));
  }
  const std::string& error() const { return error_; }

  // `argv` run inside `host`'s namespace (ip netns exec execs it: the pid is the program's).
  static std::vector<std::string> inside(const Host& host, std::vector<std::string> argv) {
    argv.insert(argv.begin(), {"/usr/sbin/ip", "netns", "exec", host.ns});
    return argv;
  }

 private:
  static bool ip(std::vector<std::string> args) {
    args.insert(args.begin(), "/usr/sbin/ip");
    process::ChildProcess p(args, {}, "/dev/null");
    return p.wait(std::chrono::seconds(10)).value_or(-1) == 0;
  }
  const std::string& veth(const Host& h) const { return &h == &a_ ? va_ : vb_; }
  static bool iptables(const Host& h, std::vector<std::string> args) {
    args.insert(args.begin(), {"netns", "exec", h.ns, "iptables", "-w", "5"});
    return ip(std::move(args));
  }
  bool fail(const std::string& why) {
    error_ = why;
    return false;
  }
  Host a_, b_;
  std::string va_, vb_;
  bool ok_ = false;
  std::string error_;
  std::vector<std::unique_ptr<process::ChildProcess>> impairers_;
};

}  // namespace aeroact::test
