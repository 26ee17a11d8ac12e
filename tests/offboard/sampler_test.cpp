// The flow-matching sampler against analytic flows, the guidance index arithmetic and formulas,
// and the mixture field's VJP against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "aeroact/sampler/flow.hpp"
#include "aeroact/sampler/mixture.hpp"

namespace {

using namespace aeroact::sampler;

Chunk constant_chunk(double value, int rows = 24, int cols = 9) {
  return Chunk::Constant(rows, cols, value);
}

Chunk random_chunk(std::mt19937_64& rng, double scale = 1.0) {
  return scale * gaussian_noise(24, 9, rng);
}

int nearest(const Chunk& x, const std::vector<Chunk>& modes) {
  int best = 0;
  for (size_t k = 1; k < modes.size(); ++k)
    if ((x - modes[k]).norm() < (x - modes[best]).norm()) best = static_cast<int>(k);
  return best;
}

TEST(Sampler, SinglePointTargetIsReachedExactlyWithAnyStepCount) {
  std::mt19937_64 rng(7);
  const Chunk target = random_chunk(rng, 2.0);
  MixtureField f({{target, 0.0, 1.0}});
  for (int steps : {1, 2, 4, 10}) {
    const Chunk x0 = gaussian_noise(24, 9, rng);
    const auto r = sample(f.field(), x0, {}, {steps, 5.0});
    EXPECT_LT((r.chunk - target).cwiseAbs().maxCoeff(), 1e-12) << steps << " steps";
    EXPECT_EQ(r.field_evaluations, steps);
  }
}

TEST(Sampler, GaussianMixtureModesAreReachedWithTheirWeights) {
  // Two well separated narrow modes, weights 0.3 / 0.7. Integrated finely (64 Euler steps), the
  // exact field lands next to a mode and picks the modes with their weights. (With 4 steps the
  // same exact field picks the light mode about 1 % of the time: few-step sampling needs a field
  // trained for it; see the note in flow.hpp.)
  std::mt19937_64 rng(11);
  const Chunk a = constant_chunk(1.5), b = constant_chunk(-1.0);
  MixtureField f({{a, 0.05, 0.3}, {b, 0.05, 0.7}});
  const int n = 1000;
  int in_a = 0;
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const auto r = sample(f.field(), gaussian_noise(24, 9, rng), {}, {64, 5.0});
    const int k = nearest(r.chunk, {a, b});
    in_a += k == 0;
    // Per element RMS distance to the chosen mode, against the mode's own spread 0.05.
    worst = std::max(worst, (r.chunk - (k == 0 ? a : b)).norm() / std::sqrt(216.0));
  }
  const double p = static_cast<double>(in_a) / n;
  const double sd = std::sqrt(0.3 * 0.7 / n);
  EXPECT_NEAR(p, 0.3, 4 * sd) << in_a << " of " << n;
  EXPECT_LT(worst, 0.1);
}

TEST(Sampler, SelfGuidanceIndexArithmeticIsThePapers) {
  // d = floor(t_infer / t_data), s = floor(t_interval / t_data), s + d <= p.
  auto o = self_guidance_overlap(0.184, 0.5, 0.1, 24);
  EXPECT_EQ(o.prefix, 1);
  EXPECT_EQ(o.executed, 5);
  o = self_guidance_overlap(0.8, 0.2, 0.1, 24);
  EXPECT_EQ(o.prefix, 8);
  EXPECT_EQ(o.executed, 2);
  o = self_guidance_overlap(0.3, 0.3, 0.1, 24);  // 0.3 / 0.1 is 3, not 2.999...
  EXPECT_EQ(o.prefix, 3);
  EXPECT_EQ(o.executed, 3);
  o = self_guidance_overlap(0.8, 2.0, 0.1, 24);  // only 4 actions of the previous chunk are left
  EXPECT_EQ(o.prefix, 4);
  o = self_guidance_overlap(0.8, 2.4, 0.1, 24);  // the previous chunk has run out
  EXPECT_EQ(o.prefix, 0);
}

TEST(Sampler, SelfGuidedPrefixEqualsThePreviousSuffix) {
  std::mt19937_64 rng(3);
  const Chunk previous = random_chunk(rng);
  const Chunk model_target = random_chunk(rng);
  MixtureField f({{model_target, 0.0, 1.0}});
  Guidance g;
  g.mode = GuidanceMode::Self;
  g.previous = &previous;
  g.overlap = self_guidance_overlap(0.8, 0.5, 0.1, 24);  // d = 8, s = 5
  const auto r = sample(f.field(), gaussian_noise(24, 9, rng), g, {4, 5.0});
  EXPECT_EQ(r.applied, GuidanceMode::Self);
  EXPECT_EQ(r.guided_prefix, 8);
  for (int i = 0; i < 8; ++i)
    EXPECT_LT((r.chunk.row(i) - previous.row(5 + i)).cwiseAbs().maxCoeff(), 1e-12) << "row " << i;
  // The rest is the model's (here: its single target).
  EXPECT_LT((r.chunk.bottomRows(16) - model_target.bottomRows(16)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Sampler, GuidedChunksKeepThePreviousChunksMode) {
  // Two modes that differ everywhere: unguided samples pick both about equally. Guided by a
  // previous chunk in mode A, RTC (exact VJP) integrated finely keeps mode A every time; at the
  // service's 4 steps every guidance mode keeps it far more often than chance. (Hard prefix
  // replacement alone is not conditioning: finely integrated it keeps mode A only ~70 % of the
  // time, the suffix still follows its own noise; recorded in the note, not asserted.)
  std::mt19937_64 rng(5);
  const Chunk a = constant_chunk(0.8), b = constant_chunk(-0.8);
  MixtureField f({{a, 0.05, 0.5}, {b, 0.05, 0.5}});
  auto guidance_for = [&](GuidanceMode mode) {
    Guidance g;
    g.mode = mode;
    g.previous = &a;
    g.overlap = mode == GuidanceMode::Self ? self_guidance_overlap(0.8, 0.5, 0.1, 24) : rtc_overlap(0.8, 0.8, 0.1, 24);
    return g;
  };
  const int n = 400;
  int unguided_a = 0, rtc_fine_a = 0;
  std::map<GuidanceMode, int> in_a;
  for (int i = 0; i < n; ++i) {
    const Chunk x0 = gaussian_noise(24, 9, rng);
    unguided_a += nearest(sample(f.field(), x0, {}, {4, 5.0}).chunk, {a, b}) == 0;
    rtc_fine_a += nearest(sample(f.field(), x0, guidance_for(GuidanceMode::Rtc), {32, 5.0}).chunk, {a, b}) == 0;
    for (auto mode : {GuidanceMode::Self, GuidanceMode::Rtc, GuidanceMode::RtcHard})
      in_a[mode] += nearest(sample(f.field(), x0, guidance_for(mode), {4, 5.0}).chunk, {a, b}) == 0;
  }
  EXPECT_NEAR(unguided_a, n / 2, n / 8);
  EXPECT_GE(rtc_fine_a, n * 99 / 100);
  for (const auto& [mode, count] : in_a) EXPECT_GE(count, n * 70 / 100) << to_string(mode);
}

TEST(Sampler, RtcMaskMatchesTheFormula) {
  // H = 24, d = 8, s = 8: eight ones, c = (16 - i) / 9, W = c (e^c - 1) / (e - 1), zeros from 16.
  const auto w = rtc_mask(24, {8, 8});
  const double expected[] = {0.741, 0.533, 0.368, 0.240, 0.145, 0.077, 0.032, 0.008};
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(w[i], 1.0);
  for (int i = 8; i < 16; ++i) {
    const double c = (16.0 - i) / 9.0;
    EXPECT_NEAR(w[i], c * (std::exp(c) - 1) / (std::exp(1.0) - 1), 1e-15);
    EXPECT_NEAR(w[i], expected[i - 8], 5e-4) << i;
  }
  for (int i = 16; i < 24; ++i) EXPECT_EQ(w[i], 0.0);
  // Weight: beta at sigma 0; (1-s)/s (s^2 + (1-s)^2) / (1-s)^2 = 2 at sigma 0.5.
  EXPECT_EQ(rtc_weight(0.0, 5.0), 5.0);
  EXPECT_NEAR(rtc_weight(0.5, 5.0), 2.0, 1e-15);
  EXPECT_NEAR(rtc_weight(0.75, 5.0), (0.25 / 0.75) * (0.5625 + 0.0625) / 0.0625, 1e-12);
  // RTC's bound d <= s <= H - d.
  const auto o = rtc_overlap(0.8, 0.3, 0.1, 24);
  EXPECT_EQ(o.executed, 3);
  EXPECT_EQ(o.prefix, 3);
}

TEST(Sampler, MixtureVjpMatchesFiniteDifferences) {
  std::mt19937_64 rng(13);
  MixtureField f({{random_chunk(rng), 0.3, 0.4}, {random_chunk(rng), 0.1, 0.6}, {random_chunk(rng), 0.0, 0.2}});
  for (double sigma : {0.0, 0.25, 0.6}) {
    const Chunk x = random_chunk(rng);
    const Chunk e = random_chunk(rng);
    const Chunk jt = f.vjp(x, sigma, e);
    // Directional check along random u: e . (J u) == (J^T e) . u.
    for (int k = 0; k < 3; ++k) {
      const Chunk u = random_chunk(rng);
      const double h = 1e-6;
      const Chunk ju = (f.velocity(x + h * u, sigma) - f.velocity(x - h * u, sigma)) / (2 * h);
      EXPECT_NEAR(e.cwiseProduct(ju).sum(), jt.cwiseProduct(u).sum(), 1e-5 * (1 + std::abs(jt.cwiseProduct(u).sum())))
          << "sigma " << sigma;
    }
  }
}

TEST(Sampler, RefusesBadFieldOutputAndRtcWithoutVjp) {
  std::mt19937_64 rng(1);
  FlowField nan_field;
  nan_field.velocity = [](const Chunk& x, double) {
    Chunk v = Chunk::Zero(x.rows(), x.cols());
    v(3, 4) = std::nan("");
    return v;
  };
  try {
    sample(nan_field, gaussian_noise(24, 9, rng), {}, {});
    FAIL() << "accepted a NaN velocity";
  } catch (const SamplerError& e) {
    EXPECT_NE(std::string(e.what()).find("action 3, dimension 4"), std::string::npos) << e.what();
  }
  FlowField wrong_shape;
  wrong_shape.velocity = [](const Chunk&, double) { return Chunk::Zero(8, 9); };
  EXPECT_THROW(sample(wrong_shape, gaussian_noise(24, 9, rng), {}, {}), SamplerError);
  MixtureField f({{constant_chunk(0), 0.0, 1.0}});
  FlowField no_vjp;
  no_vjp.velocity = f.field().velocity;
  const Chunk prev = constant_chunk(1);
  Guidance g{GuidanceMode::Rtc, &prev, {4, 4}};
  EXPECT_THROW(sample(no_vjp, gaussian_noise(24, 9, rng), g, {}), SamplerError);
  g.mode = GuidanceMode::RtcHard;  // fine without one
  const auto r = sample(no_vjp, gaussian_noise(24, 9, rng), g, {});
  EXPECT_LT((r.chunk.topRows(4) - prev.topRows(4)).cwiseAbs().maxCoeff(), 1e-12);
}

// Three vehicles' samples in lock step, each with its own field (context), guidance and noise:
// every item comes out as it does sampled alone, the model is called once per step for all of
// them (not once per item), and an item whose field output is bad fails alone.
TEST(Sampler, ABatchSamplesEachItemAsAloneWithOneCallPerStep) {
  std::mt19937_64 rng(21);
  std::vector<MixtureField> fields;
  for (int i = 0; i < 3; ++i)
    fields.emplace_back(std::vector<MixtureComponent>{{random_chunk(rng), 0.2, 0.5}, {random_chunk(rng), 0.1, 0.5}});
  const Chunk prev0 = random_chunk(rng), prev2 = random_chunk(rng);
  std::vector<BatchItem> items = {
      {gaussian_noise(24, 9, rng), Guidance{GuidanceMode::Self, &prev0, {3, 2}}},
      {gaussian_noise(24, 9, rng), Guidance{}},
      {gaussian_noise(24, 9, rng), Guidance{GuidanceMode::Rtc, &prev2, {3, 5}}},
  };
  int velocity_calls = 0, vjp_calls = 0;
  std::vector<size_t> vjp_items;
  int poison = -1;  // an item whose velocity comes back NaN
  BatchFlowField batch;
  batch.velocity = [&](const BatchFlowField::Items& which, const std::vector<Chunk>& xs, double sigma) {
    ++velocity_calls;
    std::vector<Chunk> out;
    for (size_t k = 0; k < which.size(); ++k) {
      out.push_back(fields[which[k]].velocity(xs[k], sigma));
      if (static_cast<int>(which[k]) == poison) out.back()(0, 0) = std::nan("");
    }
    return out;
  };
  batch.vjp = [&](const BatchFlowField::Items& which, const std::vector<Chunk>& xs, double sigma,
                  const std::vector<Chunk>& es) {
    ++vjp_calls;
    vjp_items = which;
    std::vector<Chunk> out;
    for (size_t k = 0; k < which.size(); ++k) out.push_back(fields[which[k]].vjp(xs[k], sigma, es[k]));
    return out;
  };
  const SamplerSettings settings{4, 5.0};
  const auto got = sample_batch(batch, items, settings);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(velocity_calls, 4);
  EXPECT_EQ(vjp_calls, 4);
  EXPECT_EQ(vjp_items, (std::vector<size_t>{2}));  // only the RTC-guided item needs the Jacobian
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(got[i].error.empty()) << got[i].error;
    const auto alone = sample(fields[i].field(), items[i].x0, items[i].guidance, settings);
    EXPECT_LT((got[i].result.chunk - alone.chunk).cwiseAbs().maxCoeff(), 1e-12) << "item " << i;
    EXPECT_EQ(got[i].result.applied, alone.applied);
    EXPECT_EQ(got[i].result.guided_prefix, alone.guided_prefix);
    EXPECT_EQ(got[i].result.field_evaluations, 4);
  }
  EXPECT_GT((got[0].result.chunk - got[1].result.chunk).cwiseAbs().maxCoeff(),
            0.1);  // distinct fields, distinct chunks

  poison = 1;
  velocity_calls = 0;
  const auto bad = sample_batch(batch, items, settings);
  EXPECT_NE(bad[1].error.find("velocity at sigma 0"), std::string::npos) << bad[1].error;
  EXPECT_NE(bad[1].error.find("not finite"), std::string::npos) << bad[1].error;
  for (size_t i : {0u, 2u}) {
    ASSERT_TRUE(bad[i].error.empty()) << bad[i].error;
    EXPECT_LT((bad[i].result.chunk - got[i].result.chunk).cwiseAbs().maxCoeff(), 1e-12) << "item " << i;
  }
  EXPECT_EQ(velocity_calls, 4);
}

}  // namespace
