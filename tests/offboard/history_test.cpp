// The strided history: slot times, start-up padding, gaps, refusals with reasons; JPEG decoding;
// its pool of pixel buffers.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aeroact/observation/history.hpp"

namespace {

using namespace aeroact::observation;

constexpr int64_t kMs = 1'000'000;

std::shared_ptr<Frame> frame_at(int64_t stamp_ns, int w = 320, int h = 240) {
  auto f = std::make_shared<Frame>();
  f->stamp_ns = stamp_ns;
  f->width = w, f->height = h;
  f->rgb.assign(static_cast<size_t>(w) * h * 3, static_cast<uint8_t>(stamp_ns / (100 * kMs)));
  return f;
}

std::vector<uint8_t> jpeg_of(int w, int h, uint8_t value) {
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(value, value / 2, 255 - value));
  std::vector<uint8_t> out;
  cv::imencode(".jpg", img, out);
  return out;
}

TEST(History, SlotsAreStrideApartEndingAtTheNewestFrame) {
  StridedHistory h({});
  const int64_t t0 = 1000 * kMs;
  for (int i = 0; i < 40; ++i) ASSERT_EQ(h.push_decoded(frame_at(t0 + i * 100 * kMs), t0 + i * 100 * kMs), "");
  const auto s = h.select();
  ASSERT_EQ(s.frames.size(), 9u);
  EXPECT_EQ(s.padded, 0);
  EXPECT_EQ(s.gaps, 0);
  EXPECT_EQ(s.t_newest_ns, t0 + 39 * 100 * kMs);
  for (int j = 0; j < 9; ++j)  // oldest first: 2.4 s, 2.1 s, ... 0 s before the newest
    EXPECT_EQ(s.frames[j]->stamp_ns, s.t_newest_ns - (8 - j) * 300 * kMs) << j;
  EXPECT_LE(h.size(), 27u);  // keeps what the oldest slot needs, not everything
}

TEST(History, PadsWithTheOldestFrameWhileFilling) {
  HistorySettings cfg;
  StridedHistory h(cfg);
  EXPECT_TRUE(h.select().frames.empty());
  const int64_t t0 = 5000 * kMs;
  for (int i = 0; i < 7; ++i) ASSERT_EQ(h.push_decoded(frame_at(t0 + i * 100 * kMs), t0 + i * 100 * kMs), "");
  // 0.6 s of frames: slots at 0, 0.3, 0.6 s back are real, the six older ones padded.
  const auto s = h.select();
  EXPECT_EQ(s.padded, 6);
  for (int j = 0; j <= 6; ++j) EXPECT_EQ(s.frames[j]->stamp_ns, t0) << "slot " << j << " repeats the oldest frame";
  EXPECT_EQ(s.frames[7]->stamp_ns, t0 + 300 * kMs);
  EXPECT_EQ(s.frames[8]->stamp_ns, t0 + 600 * kMs);
  // h = 1 (the paper's single-frame ablation): only the newest.
  cfg.frames = 1;
  StridedHistory single(cfg);
  ASSERT_EQ(single.push_decoded(frame_at(t0), t0), "");
  EXPECT_EQ(single.select().frames.size(), 1u);
  EXPECT_EQ(single.select().padded, 0);
}

TEST(History, DroppedFramesAreGapsFilledByTheNearestFrame) {
  StridedHistory h({});
  const int64_t t0 = 1000 * kMs;
  for (int i = 0; i < 30; ++i) {
    if (i >= 10 && i <= 20) continue;  // 1.1 s without frames
    ASSERT_EQ(h.push_decoded(frame_at(t0 + i * 100 * kMs), t0 + i * 100 * kMs), "");
  }
  const auto s = h.select();
  EXPECT_EQ(s.padded, 0);
  EXPECT_GE(s.gaps, 2);
}

TEST(History, RefusesBadFramesWithTheReasonAndKeepsTheGoodOnes) {
  StridedHistory h({});
  const int64_t now = 10'000 * kMs;
  ASSERT_EQ(h.push_decoded(frame_at(now - 50 * kMs), now), "");
  EXPECT_NE(h.push_decoded(frame_at(0), now).find("stamp is zero"), std::string::npos);
  EXPECT_NE(h.push_decoded(frame_at(now - 60 * kMs), now).find("not after the previous"), std::string::npos);
  EXPECT_NE(h.push_decoded(frame_at(now - 50 * kMs), now).find("not after the previous"), std::string::npos);
  EXPECT_NE(h.push_decoded(frame_at(now + 900 * kMs), now).find("in the future"), std::string::npos);
  EXPECT_NE(h.push_decoded(frame_at(now - 3000 * kMs), now).find("stale"), std::string::npos);
  EXPECT_NE(h.push_decoded(frame_at(now, 640, 480), now).find("size 640x480, expected 320x240"), std::string::npos);
  EXPECT_NE(h.push(now, "png", jpeg_of(320, 240, 10), now).find("not JPEG"), std::string::npos);
  auto jpeg = jpeg_of(320, 240, 10);
  jpeg.resize(jpeg.size() / 3);  // truncated
  jpeg[0] = 0;                   // and without its start marker
  EXPECT_NE(h.push(now, "jpeg", jpeg, now).find("not a JPEG"), std::string::npos);
  EXPECT_EQ(h.size(), 1u);
}

TEST(History, DecodesJpegToRgb) {
  StridedHistory h({});
  const int64_t now = 10'000 * kMs;
  ASSERT_EQ(h.push(now, "rgb8; jpeg compressed bgr8", jpeg_of(320, 240, 200), now), "");
  const auto s = h.select();
  const auto& f = *s.frames.back();
  EXPECT_EQ(f.width, 320);
  ASSERT_EQ(f.rgb.size(), 320u * 240 * 3);
  // BGR (200, 100, 55) encoded -> RGB (55, 100, 200) decoded, within JPEG error.
  EXPECT_NEAR(f.rgb[0], 55, 4);
  EXPECT_NEAR(f.rgb[1], 100, 4);
  EXPECT_NEAR(f.rgb[2], 200, 4);
  EXPECT_FALSE(f.jpeg.empty());
  EXPECT_NE(h.push(now + 100 * kMs, "jpeg", jpeg_of(160, 120, 1), now + 100 * kMs).find("size 160x120"),
            std::string::npos);
}

// A camera-like frame (smooth random colours), different for each k.
std::vector<uint8_t> textured_jpeg(int k) {
  cv::RNG rng(static_cast<uint64_t>(k) + 1);
  cv::Mat coarse(24, 32, CV_8UC3), img;
  rng.fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, img, cv::Size(320, 240), 0, 0, cv::INTER_LINEAR);
  std::vector<uint8_t> out;
  cv::imencode(".jpg", img, out);
  return out;
}

// What OpenCV alone makes of a JPEG, in RGB: the independent decode the history must match.
std::vector<uint8_t> reference_rgb(const std::vector<uint8_t>& jpeg) {
  cv::Mat rgb;
  cv::cvtColor(cv::imdecode(jpeg, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
  return {rgb.data, rgb.data + rgb.total() * 3};
}

long minor_faults_of_this_thread() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_minflt;
}

TEST(History, AFramesPixelsStayItsOwnWhileHeldAndItsBufferIsReusedAfter) {
  StridedHistory h({});
  h.reserve_buffers(4);
  EXPECT_EQ(h.buffers_ready(), 4u);
  const int64_t t0 = 10'000 * kMs, period = 33 * kMs;
  std::vector<std::vector<uint8_t>> jpegs;
  for (int k = 0; k < 121; ++k) jpegs.push_back(textured_jpeg(k));
  ASSERT_EQ(h.push(t0, "jpeg", jpegs[0], t0), "");
  auto held = h.select().frames.back();  // as an inference holds its selection
  for (int k = 1; k < 121; ++k) ASSERT_EQ(h.push(t0 + k * period, "jpeg", jpegs[k], t0 + k * period), "") << k;
  ASSERT_GT(h.select().frames.front()->stamp_ns, t0) << "the first frame has left the history";
  // No later frame was decoded into its buffer.
  EXPECT_EQ(held->rgb, reference_rgb(jpegs[0]));
  EXPECT_EQ(held->stamp_ns, t0);
  const size_t ready = h.buffers_ready();
  const uint8_t* held_pixels = held->rgb.data();
  held.reset();
  EXPECT_EQ(h.buffers_ready(), ready + 1) << "the last holder gave its buffer back";
  ASSERT_EQ(h.push(t0 + 121 * period, "jpeg", jpegs[0], t0 + 121 * period), "");
  EXPECT_EQ(h.select().frames.back()->rgb.data(), held_pixels) << "the next frame is decoded into it";
  // Decoded in place over another frame's pixels: the JPEG's pixels, none of the old ones.
  EXPECT_EQ(h.select().frames.back()->rgb, reference_rgb(jpegs[0]));
  EXPECT_EQ(h.select().frames[7]->rgb, reference_rgb(jpegs[121 - 9]));
}

TEST(History, BuffersReservedForTheCameraRateServeItsFramesWithoutPageFaults) {
  HistorySettings cfg;  // h = 9, a 30 Hz camera
  StridedHistory h(cfg);
  h.reserve_buffers(cfg.frames_alive());
  EXPECT_EQ(h.buffers_ready(), cfg.frames_alive());
  const int64_t t0 = 10'000 * kMs, period = 1'000'000'000 / 30;
  std::vector<std::vector<uint8_t>> jpegs;
  for (int k = 0; k < 8; ++k) jpegs.push_back(textured_jpeg(k));
  ASSERT_EQ(h.push(t0, "jpeg", jpegs[0], t0), "");  // the decoder's own first allocations
  const long before = minor_faults_of_this_thread();
  size_t least_ready = h.buffers_ready();
  const int frames = 150;  // 5 s: the history fills and then turns over
  for (int k = 1; k <= frames; ++k) {
    const int64_t t = t0 + k * period;
    ASSERT_EQ(h.push(t, "jpeg", jpegs[static_cast<size_t>(k) % jpegs.size()], t), "") << k;
    least_ready = std::min(least_ready, h.buffers_ready());
  }
  const long faults = minor_faults_of_this_thread() - before;
  // Fresh pixel buffers would cost 57 pages each (320x240x3 bytes), ~4900 faults here. What is
  // left: the pages of the JPEG copies the frames keep (fresh until the history turns over),
  // and a page a frame of slack.
  size_t jpeg_bytes = 0;
  for (const auto& j : jpegs) jpeg_bytes = std::max(jpeg_bytes, j.size());
  const long jpeg_pages = static_cast<long>(cfg.frames_alive() * (jpeg_bytes / 4096 + 2));
  EXPECT_LT(faults, jpeg_pages + frames) << faults << " page faults in " << frames << " frames";
  // What the history kept never emptied the pool: h frames an inference holds remain.
  EXPECT_GE(least_ready, static_cast<size_t>(cfg.frames));
}

}  // namespace
