#pragma once
// Two hosts on one machine for the tests: a pair of network namespaces made by the test (named
// with its pid, so parallel runs never share one), joined by a veth pair with multicast off (as
// on WiFi), each end with its own address; removed again when the object goes. Nothing leaves
// them: the namespaces have no other interface. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN).
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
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
    process::ChildProcess p({"/usr/sbin/ip", "netns", "exec", host.ns, "cat",
                             "/sys/class/net/" + (&host == &a_ ? va_ : vb_) + "/statistics/rx_bytes"},
                            {}, out);
    if (p.wait(std::chrono::seconds(10)).value_or(-1) != 0) return 0;
    std::ifstream in(out);
    uint64_t n = 0;
    in >> n;
    std::remove(out.c_str());
    return n;
  }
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
  Host a_, b_;
  std::string va_, vb_;
  bool ok_ = false;
};

}  // namespace aeroact::test
