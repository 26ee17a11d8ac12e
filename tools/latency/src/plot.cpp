#include "aeroact/latency/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace aeroact::latency {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);
const std::array<cv::Scalar, kStages> kColours{
    cv::Scalar(180, 119, 31),  cv::Scalar(14, 127, 255), cv::Scalar(44, 160, 44), cv::Scalar(40, 39, 214),
    cv::Scalar(189, 103, 148), cv::Scalar(75, 86, 140),  cv::Scalar(0, 0, 0)};

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.4, cv::Scalar c = kBlack) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// A "nice" tick step for a span: 1, 2 or 5 times a power of ten.
double tick_step(double span, int ticks) {
  const double raw = span / std::max(ticks, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw > 0 ? raw : 1)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

// Axes in a panel: maps data to pixels, draws the frame, ticks and labels.
struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  int px(double x) const { return area.x + static_cast<int>((x - x0) / (x1 - x0) * area.width); }
  int py(double y) const { return area.y + area.height - static_cast<int>((y - y0) / (y1 - y0) * area.height); }
  void draw(cv::Mat& img, const std::string& xlabel, const std::string& ylabel, const std::string& title) const {
    cv::rectangle(img, area, kBlack, 1);
    const double xs = tick_step(x1 - x0, 5), ys = tick_step(y1 - y0, 4);
    for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-12; x += xs) {
      cv::line(img, {px(x), area.y + area.height}, {px(x), area.y + area.height + 4}, kBlack);
      text(img, fmt(xs < 1 ? "%.1f" : "%.0f", x), {px(x) - 10, area.y + area.height + 16}, 0.35);
    }
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-12; y += ys) {
      cv::line(img, {area.x + 1, py(y)}, {area.x + area.width - 1, py(y)}, kGrey);
      text(img, fmt(ys < 1 ? "%.1f" : "%.0f", y), {area.x - 38, py(y) + 4}, 0.35);
    }
    cv::rectangle(img, area, kBlack, 1);
    text(img, xlabel, {area.x + area.width / 2 - 30, area.y + area.height + 32}, 0.4);
    text(img, ylabel, {area.x - 38, area.y - 8}, 0.4);
    text(img, title, {area.x, area.y - 22}, 0.45);
  }
};

void save(const std::string& path, const cv::Mat& img) {
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

}  // namespace

void write_histograms(const std::string& path, const std::deque<ChunkLatency>& chunks, const std::string& title) {
  const int cols = 2, rows = (kStages + 1) / 2, pw = 460, ph = 230;
  cv::Mat img(rows * ph + 40, cols * pw, CV_8UC3, kWhite);
  text(img, title, {10, 24}, 0.6);
  for (int k = 0; k < kStages; ++k) {
    std::vector<double> ms;
    for (const auto& c : chunks)
      if (c.stage_s[k]) ms.push_back(*c.stage_s[k] * 1e3);
    const int r = k / cols, col = k % cols;
    const cv::Rect area(col * pw + 60, 40 + r * ph + 40, pw - 90, ph - 90);
    const auto p = percentiles(ms);
    const std::string head = std::string(kStageNames[k]) + "  n=" + std::to_string(ms.size()) +
                             fmt("  p50 %.2f", p.p50) + fmt("  p99 %.2f ms", p.p99);
    if (ms.empty()) {
      Axes{area, 0, 1, 0, 1}.draw(img, "ms", "chunks", head + " (no data)");
      continue;
    }
    double lo = *std::min_element(ms.begin(), ms.end()), hi = *std::max_element(ms.begin(), ms.end());
    if (hi - lo < 1e-3) lo -= 0.5, hi += 0.5;
    const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(ms.size()))) * 2, 5, 40);
    std::vector<int> counts(static_cast<size_t>(bins), 0);
    for (double v : ms)
      ++counts[static_cast<size_t>(std::min(bins - 1, static_cast<int>((v - lo) / (hi - lo) * bins)))];
    const int top = *std::max_element(counts.begin(), counts.end());
    const Axes ax{area, lo, hi, 0, top * 1.1};
    for (int b = 0; b < bins; ++b) {
      const double a = lo + (hi - lo) * b / bins, e = lo + (hi - lo) * (b + 1) / bins;
      cv::rectangle(img, cv::Point(ax.px(a), ax.py(counts[static_cast<size_t>(b)])), cv::Point(ax.px(e), ax.py(0)),
                    kColours[k], cv::FILLED);
    }
    for (double q : {p.p50, p.p99}) cv::line(img, {ax.px(q), area.y}, {ax.px(q), area.y + area.height}, kBlack, 1);
    ax.draw(img, "ms", "chunks", head);
  }
  save(path, img);
}

void write_time_series(const std::string& path, const std::deque<ChunkLatency>& chunks, const std::string& title) {
  const int w = 1000, h = 480;
  cv::Mat img(h, w, CV_8UC3, kWhite);
  const cv::Rect area(70, 60, w - 260, h - 120);
  if (chunks.empty()) {
    Axes{area, 0, 1, 0, 1}.draw(img, "s since the first capture", "ms", title + " (no data)");
    save(path, img);
    return;
  }
  const int64_t t0 = chunks.front().capture_ns;
  double t1 = 1e-3, top = 1e-3;
  for (const auto& c : chunks) {
    t1 = std::max(t1, static_cast<double>(c.capture_ns - t0) * 1e-9);
    for (const auto& s : c.stage_s)
      if (s) top = std::max(top, *s * 1e3);
  }
  const Axes ax{area, 0, t1, std::min(0.0, -0.02 * top), top * 1.1};
  for (int k = 0; k < kStages; ++k) {
    std::vector<cv::Point> pts;
    for (const auto& c : chunks)
      if (c.stage_s[k])
        pts.emplace_back(ax.px(static_cast<double>(c.capture_ns - t0) * 1e-9), ax.py(*c.stage_s[k] * 1e3));
    if (pts.size() >= 2) cv::polylines(img, pts, false, kColours[k], k == kStages - 1 ? 2 : 1, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 2, kColours[k], cv::FILLED);
    cv::line(img, {area.x + area.width + 20, 80 + 22 * k}, {area.x + area.width + 45, 80 + 22 * k}, kColours[k], 3);
    text(img, kStageNames[k], {area.x + area.width + 52, 84 + 22 * k});
  }
  // Refused chunks as red marks along the bottom.
  for (const auto& c : chunks)
    if (!c.accepted)
      cv::drawMarker(img, {ax.px(static_cast<double>(c.capture_ns - t0) * 1e-9), area.y + area.height - 6},
                     cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 8);
  ax.draw(img, "s since the first capture", "ms", title);
  text(img, "x: refused chunk", {area.x + area.width + 20, 84 + 22 * kStages}, 0.4, cv::Scalar(0, 0, 255));
  save(path, img);
}

}  // namespace aeroact::latency
