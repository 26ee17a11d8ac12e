// aeroact-link-impair: one direction of an impaired link, in userspace (this kernel has no
// netem). An iptables rule hands the packets arriving on an interface to an NFQUEUE; this
// program holds each for the link delay (with jitter) and then lets it through. Loss is the
// rule beside it (`-m statistic --mode random --probability P -j DROP`, on the receiver's INPUT:
// a drop on the sender's OUTPUT fails the send and DDS resends at once, which is no loss).
#include <arpa/inet.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <string>

extern "C" {
#include <libnetfilter_queue/libnetfilter_queue.h>
}

#include "aeroact/impair/delay_line.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-link-impair --queue N --delay-ms D [options]

Holds every packet iptables hands to NFQUEUE N for D ms x (1 +- jitter, uniform), then accepts
it. Run it in the receiving host's network namespace, then add the rule there, e.g.
  iptables -A INPUT -i veth0 -m statistic --mode random --probability 0.02 -j DROP   # 2 % loss
  iptables -A INPUT -i veth0 -j NFQUEUE --queue-num N                                # the delay
Without this program listening, the rule drops what it queues (a dead impairment is a cut link,
never a silent clean one). On SIGINT/SIGTERM it lets through what it holds and prints the holds
it gave (count, mean, p50, p99, max).

options:
  --queue N        the NFQUEUE number (0..65535)
  --delay-ms D     one-way delay (ms, >= 0)
  --jitter F       +- fraction of the delay, uniform (default 0.3: 30 ms +- 9 ms)
  --seed S         the jitter's random seed (default 1)
  -h, --help       this text

exit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 the queue could not be opened (needs root
  / CAP_NET_ADMIN and the kernel's nfnetlink_queue)
)";

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Queue {
  aeroact::impair::DelayLine* line;
};

int on_packet(nfq_q_handle*, nfgenmsg*, nfq_data* nfa, void* data) {
  const auto* header = nfq_get_msg_packet_hdr(nfa);
  if (header) static_cast<Queue*>(data)->line->push(ntohl(header->packet_id), now_ns());
  return 0;
}

[[noreturn]] void usage_error(const std::string& why) {
  std::cerr << "aeroact-link-impair: " << why << "\n(see --help)\n";
  std::exit(2);
}

double number(int argc, char** argv, int& i, const std::string& flag) {
  if (i + 1 >= argc) usage_error(flag + " needs a value");
  const std::string text = argv[++i];
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    usage_error(flag + ": '" + text + "' is not a number");
  }
}

}  // namespace

int main(int argc, char** argv) {
  double queue_num = -1, delay_ms = -1, jitter = 0.3, seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--queue")
      queue_num = number(argc, argv, i, a);
    else if (a == "--delay-ms")
      delay_ms = number(argc, argv, i, a);
    else if (a == "--jitter")
      jitter = number(argc, argv, i, a);
    else if (a == "--seed")
      seed = number(argc, argv, i, a);
    else
      usage_error("unknown argument '" + a + "'");
  }
  if (queue_num < 0 || queue_num > 65535 || queue_num != static_cast<int>(queue_num))
    usage_error("--queue N (0..65535) is required");
  if (!(delay_ms >= 0)) usage_error("--delay-ms D (>= 0) is required");
  if (!(jitter >= 0 && jitter <= 1)) usage_error("--jitter must be within [0, 1]");
  aeroact::impair::DelayLine line(delay_ms * 1e-3, jitter, static_cast<uint64_t>(seed));
  Queue q{&line};

  nfq_handle* h = nfq_open();
  if (!h) {
    std::cerr << "aeroact-link-impair: cannot open netfilter queue: " << std::strerror(errno) << "\n";
    return 3;
  }
  nfq_q_handle* qh = nfq_create_queue(h, static_cast<uint16_t>(queue_num), &on_packet, &q);
  if (!qh || nfq_set_mode(qh, NFQNL_COPY_META, 0) < 0) {
    std::cerr << "aeroact-link-impair: cannot bind queue " << queue_num << ": " << std::strerror(errno)
              << " (root? nfnetlink_queue? another program on it?)\n";
    nfq_close(h);
    return 3;
  }
  // Room for what the delay holds: at 100 ms, camera frames and everything else of a mission.
  nfq_set_queue_maxlen(qh, 20000);
  nfnl_rcvbufsiz(nfq_nfnlh(h), 16 << 20);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::cout << "aeroact-link-impair ready: queue " << queue_num << ", delay " << delay_ms << " ms +- " << jitter * 100
            << " %" << std::endl;

  const int fd = nfq_fd(h);
  uint64_t overruns = 0;
  alignas(8) char buf[65536];
  while (!g_stop) {
    const int64_t next = line.next_release_ns();
    const int64_t wait_ns = next < 0 ? 100'000'000 : std::max<int64_t>(0, next - now_ns());
    pollfd p{fd, POLLIN, 0};
    // poll's resolution is a millisecond: round up, then release what is due.
    ::poll(&p, 1, static_cast<int>((wait_ns + 999'999) / 1'000'000));
    for (;;) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        nfq_handle_packet(h, buf, static_cast<int>(n));
        continue;
      }
      if (n < 0 && errno == ENOBUFS) {
        ++overruns;  // the kernel dropped queued packets: reported, as loss would be
        continue;
      }
      break;
    }
    for (const uint32_t id : line.pop_due(now_ns())) nfq_set_verdict(qh, id, NF_ACCEPT, 0, nullptr);
  }
  for (const uint32_t id : line.pop_all()) nfq_set_verdict(qh, id, NF_ACCEPT, 0, nullptr);
  nfq_destroy_queue(qh);
  nfq_close(h);
  std::cout << "aeroact-link-impair: " << line.released() << " packets held, mean " << line.hold_mean() * 1e3
            << " ms, p50 " << line.hold_quantile(0.5) * 1e3 << " ms, p99 " << line.hold_quantile(0.99) * 1e3
            << " ms, max " << line.hold_quantile(1.0) * 1e3 << " ms; receive overruns " << overruns << std::endl;
  return 0;
}
