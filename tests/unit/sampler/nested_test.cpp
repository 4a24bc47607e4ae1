// run_nested on small problems with known evidence and posteriors (truths computed here),
// reproducibility, kill-and-resume, rejected points, fixed parameters and outputs.
#include "sampler/nested.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "sampler/ellipsoid.hpp"
#include "support/test_support.hpp"

namespace sublens::sampler {
namespace {

// Independent Gaussian N(mu, sigma^2) per axis in a box [-5, 5]^d that holds it (truth: the
// normalised Gaussian integrates to 1, so ln Z = -d ln 10 up to < 1e-6).
double gaussian_log_l(const std::vector<double>& theta, const std::vector<double>& mu,
                      const std::vector<double>& sigma) {
  double sum = 0.0;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    const double z = (theta[i] - mu[i]) / sigma[i];
    sum += -0.5 * z * z - std::log(sigma[i] * std::sqrt(2 * M_PI));
  }
  return sum;
}

Settings quick_settings(int live, Method method) {
  Settings s;
  s.live_points = live;
  s.method = method;
  s.quiet = true;
  s.dlogz = 0.1;
  return s;
}

// ln Z within 3 reported errors (+ slack) of the truth, and the reported error itself sane:
// between 0.3 and 3 times Skilling's sqrt(H / K) (an inflated error would accept any ln Z).
::testing::AssertionResult EvidenceAgrees(const Result& r, double truth, double slack) {
  const double skilling = std::sqrt(r.information / r.live_points);
  if (!(r.log_z_err >= 0.3 * skilling && r.log_z_err <= 3 * skilling + 0.02))
    return ::testing::AssertionFailure() << "ln Z error " << r.log_z_err << " against sqrt(H/K) " << skilling
                                         << " (H " << r.information << ", K " << r.live_points << ")";
  if (!(std::abs(r.log_z - truth) < 3 * r.log_z_err + slack))
    return ::testing::AssertionFailure() << "ln Z " << r.log_z << " +- " << r.log_z_err << " against " << truth;
  return ::testing::AssertionSuccess();
}

TEST(SamplerNested, UniformMethodGetsGaussianEvidenceAndPosterior) {
  const std::vector<double> mu = {1.0, -2.0}, sigma = {0.5, 1.0};
  const std::vector<Prior> priors(2, Prior::uniform(-5, 5));
  const Result r = run_nested(
      priors, [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); },
      quick_settings(150, Method::kUniform));
  const double truth = -2 * std::log(10.0);
  EXPECT_TRUE(EvidenceAgrees(r, truth, 0.05));
  EXPECT_GT(r.log_z_err, 0.05);
  EXPECT_LT(r.log_z_err, 0.5);
  const auto summary = r.summarise({"x", "y"});
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(summary[i].median, mu[i], 0.15 * sigma[i]);
    EXPECT_TRUE(testing::IsClose(summary[i].upper_68 - summary[i].lower_68, 2 * sigma[i], 0.15));
    // 99% central interval of a Gaussian: +-2.5758 sigma.
    EXPECT_TRUE(testing::IsClose(summary[i].upper_99 - summary[i].lower_99, 2 * 2.5758 * sigma[i], 0.2));
  }
  EXPECT_NEAR(r.max_likelihood[0], mu[0], 0.2);
  EXPECT_NEAR(r.max_log_likelihood, gaussian_log_l(mu, mu, sigma), 0.1);
  // E_post[ln L] of a 2-D Gaussian well inside its prior: the peak's ln L minus d/2 = 1
  // (the weighted mean's scatter at 150 live points is ~0.1).
  EXPECT_NEAR(r.posterior_mean_log_likelihood(), gaussian_log_l(mu, mu, sigma) - 1.0, 0.25);
  EXPECT_EQ(r.termination, "dlogz");
  double total = 0;
  for (double lw : r.log_weight) total += std::exp(lw);
  EXPECT_NEAR(total, 1.0, 1e-9);
}

TEST(SamplerNested, SliceMethodGetsCorrelatedGaussianAndNeverReturnsUnmovedPoints) {
  // 6-D Gaussian with correlation 0.9 between neighbours' latent factor: C = 0.1 I + 0.9 J.
  const int d = 6;
  const std::vector<Prior> priors(d, Prior::uniform(-5, 5));
  // ln N(x; 0, C) with C^-1 = (I - (0.9/(0.1 + 0.9 d)) J) / 0.1 (Sherman-Morrison), det C =
  // 0.1^(d-1) (0.1 + 0.9 d).
  const double log_det = (d - 1) * std::log(0.1) + std::log(0.1 + 0.9 * d);
  auto log_l = [&](const std::vector<double>& x) {
    double sum = 0, sum2 = 0;
    for (double v : x) {
      sum += v;
      sum2 += v * v;
    }
    const double quad = (sum2 - 0.9 / (0.1 + 0.9 * d) * sum * sum) / 0.1;
    return -0.5 * quad - 0.5 * log_det - 0.5 * d * std::log(2 * M_PI);
  };
  const double truth = -d * std::log(10.0);
  // Both first brackets of a slice: the ellipsoid's chord and Neal's stepping out.
  for (const SliceBracket bracket : {SliceBracket::kChord, SliceBracket::kSteppingOut}) {
    Settings s = quick_settings(100, Method::kSlice);
    s.slices = 8;
    s.slice.bracket = bracket;
    const Result r = run_nested(priors, log_l, s);
    const std::string name = slice_bracket_name(bracket);
    EXPECT_TRUE(EvidenceAgrees(r, truth, 0.05)) << name;
    // The posterior's sd of one coordinate: C_ii = 1.
    double mean = 0, second = 0;
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      const double w = std::exp(r.log_weight[k]);
      mean += w * r.samples[k][0];
      second += w * r.samples[k][0] * r.samples[k][0];
    }
    EXPECT_NEAR(std::sqrt(second - mean * mean), 1.0, 0.15) << name;
    // Every dead point is distinct: no chain handed back its start point.
    std::set<std::vector<double>> distinct(r.samples.begin(), r.samples.end());
    EXPECT_EQ(distinct.size(), r.samples.size()) << name;
    EXPECT_EQ(r.method, "slice");
  }
  EXPECT_EQ(parse_slice_bracket("stepping-out"), SliceBracket::kSteppingOut);
  EXPECT_THROW(parse_slice_bracket("neal"), core::InputError);
}

TEST(SamplerNested, ARunWhoseChainsFindNoPointEndsStalledInsteadOfTryingForEver) {
  // After 3000 calls the constrained region becomes unreachable (every new point -inf): the
  // run must end "stalled" once max_calls_per_new_point calls found no new point, with what it had.
  const std::vector<double> mu = {0.0, 0.0, 0.0}, sigma = {1.0, 1.0, 1.0};
  const std::vector<Prior> priors(3, Prior::uniform(-5, 5));
  const long cutoff = 3000;
  std::atomic<long> calls{0};
  auto log_l = [&](const std::vector<double>& t) -> double {
    if (++calls > cutoff) return -std::numeric_limits<double>::infinity();
    return gaussian_log_l(t, mu, sigma);
  };
  Settings s = quick_settings(50, Method::kSlice);
  const int slices = 3;  // one per dimension
  s.slices = slices;
  s.max_calls_per_new_point = 20000;
  const Result r = run_nested(priors, log_l, s);
  EXPECT_EQ(r.termination, "stalled");
  // Every chain after the cutoff failed: a failed slice chain makes at most 202 calls per
  // slice (two step-outs, max_shrink draws) over at most 11 x slices slices
  // (max_extra_slices_factor), so the calls after the cutoff need at least this many of them
  // (one chain may straddle the cutoff).
  const double max_calls_per_failed_chain = 11.0 * slices * 202;
  EXPECT_GE(r.failed_chains, static_cast<std::int64_t>((r.calls - cutoff) / max_calls_per_failed_chain) - 1)
      << r.calls << " calls";
  EXPECT_GE(r.failed_chains, 2);
  // It stops within one batch (one chain here) of the limit.
  EXPECT_GE(r.calls, cutoff + 20000);
  EXPECT_LT(r.calls, cutoff + 20000 + 10000);
  EXPECT_TRUE(std::isfinite(r.log_z));
  EXPECT_GE(r.samples.size(), 50u);
  // The default limit ends it too; a healthy run of the same problem never reaches it.
  calls = 0;
  s.max_calls_per_new_point = Settings{}.max_calls_per_new_point;
  EXPECT_EQ(run_nested(priors, log_l, s).termination, "stalled");
  auto healthy = [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); };
  const Result healthy_run = run_nested(priors, healthy, s);
  EXPECT_EQ(healthy_run.termination, "dlogz");
  EXPECT_EQ(healthy_run.failed_chains, 0);
  // Before the first bound (draws from the unit cube) one rejection proposal is a single
  // "chain": it must give up at the limit too, not after max_draws_per_proposal (10^6) calls.
  calls = 0;
  const long early_cutoff = 1000;
  auto early = [&](const std::vector<double>& t) -> double {
    if (++calls > early_cutoff) return -std::numeric_limits<double>::infinity();
    return gaussian_log_l(t, mu, sigma);
  };
  s.max_calls_per_new_point = 20000;
  const Result early_run = run_nested(priors, early, s);
  EXPECT_EQ(early_run.termination, "stalled");
  EXPECT_LE(early_run.calls, early_cutoff + 20000);
}

TEST(SamplerNested, RejectedPointsAndThrownNumericalErrorsCountAsZeroLikelihood) {
  // Half the box rejected (throws), half -inf... the rest a Gaussian: ln Z drops by ln 4.
  const std::vector<double> mu = {0.0, 0.0}, sigma = {1.0, 1.0};
  const std::vector<Prior> priors(2, Prior::uniform(-5, 5));
  auto log_l = [&](const std::vector<double>& t) -> double {
    if (t[0] < 0) throw core::NumericalError("rejected");
    if (t[1] < 0) return -std::numeric_limits<double>::infinity();
    return gaussian_log_l(t, mu, sigma);
  };
  const Result r = run_nested(priors, log_l, quick_settings(150, Method::kUniform));
  const double truth = -2 * std::log(10.0) - std::log(4.0);
  EXPECT_TRUE(EvidenceAgrees(r, truth, 0.05));
}

// A likelihood finite only on a disc of 0.28% of the prior (a Gaussian of sigma 0.15 cut at
// 2 sigma): the K = 30 first draws miss it (for this seed), so the sampler draws on until it
// holds 30 points inside, and its ln Z carries the fraction they give, ln(30 / D):
// Z = (1 - e^-2) / 100 (the Gaussian's mass inside the disc over the prior's area).
TEST(SamplerNested, NoFiniteInitialPointDrawsOnAndCorrectsTheVolume) {
  const std::vector<double> mu = {3.0, 3.0}, sigma = {0.15, 0.15};
  const std::vector<Prior> priors(2, Prior::uniform(-5, 5));
  auto log_l = [&](const std::vector<double>& t) -> double {
    if (std::hypot(t[0] - mu[0], t[1] - mu[1]) > 2 * sigma[0]) return -std::numeric_limits<double>::infinity();
    return gaussian_log_l(t, mu, sigma);
  };
  Settings s = quick_settings(30, Method::kSlice);
  s.quiet = false;
  ::testing::internal::CaptureStderr();
  const Result r = run_nested(priors, log_l, s);
  const std::string said = ::testing::internal::GetCapturedStderr();
  ASSERT_NE(said.find("no initial live point had a finite ln L"), std::string::npos) << said;
  EXPECT_NE(said.find("found 30"), std::string::npos) << said;
  EXPECT_TRUE(EvidenceAgrees(r, std::log((1 - std::exp(-2.0)) / 100), 0.3));
  // Without the draws the run cannot start.
  s.initial_draws_per_live_point = 1;
  s.quiet = true;
  EXPECT_THROW(run_nested(priors, log_l, s), core::NumericalError);
}

TEST(SamplerNested, FixedParametersAreNotSampledButPassedThrough) {
  const std::vector<Prior> priors = {Prior::fixed(7.0), Prior::uniform(-5, 5), Prior::fixed(-1.0)};
  std::atomic<int> wrong{0};
  const Result r = run_nested(
      priors,
      [&](const std::vector<double>& t) {
        if (t.size() != 3 || t[0] != 7.0 || t[2] != -1.0) ++wrong;
        return -0.5 * t[1] * t[1];
      },
      quick_settings(60, Method::kUniform));
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(r.free_dim, 1);
  // Z = sqrt(2 pi) / 10.
  EXPECT_TRUE(EvidenceAgrees(r, std::log(std::sqrt(2 * M_PI) / 10), 0.05));
  const auto s = r.summarise({"a", "b", "c"});
  EXPECT_TRUE(s[0].fixed);
  EXPECT_EQ(s[0].median, 7.0);
  EXPECT_THROW(run_nested({Prior::fixed(1.0)}, [](const std::vector<double>&) { return 0.0; },
                          quick_settings(10, Method::kUniform)),
               core::InputError);
}

TEST(SamplerNested, SameSeedAndThreadsGiveTheSameRunDifferentSeedsDiffer) {
  const std::vector<double> mu = {0.5, -0.5, 1.0}, sigma = {0.3, 0.6, 1.0};
  const std::vector<Prior> priors(3, Prior::uniform(-5, 5));
  auto log_l = [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); };
  Settings s = quick_settings(60, Method::kSlice);
  s.threads = 2;
  s.slices = 4;
  const Result a = run_nested(priors, log_l, s);
  const Result b = run_nested(priors, log_l, s);
  EXPECT_EQ(a.log_z, b.log_z);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.calls, b.calls);
  s.seed = 2;
  const Result c = run_nested(priors, log_l, s);
  EXPECT_NE(a.log_z, c.log_z);
}

TEST(SamplerNested, SlicesPerDimensionScaleWithTheFreeParametersAndOverrideSlices) {
  const std::vector<double> mu = {0.5, -0.5, 1.0}, sigma = {0.3, 0.6, 1.0};
  std::vector<Prior> priors(3, Prior::uniform(-5, 5));
  priors.push_back(Prior::fixed(2.0));  // fixed parameters do not count
  auto log_l = [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); };
  Settings s = quick_settings(30, Method::kSlice);
  s.slices = 4;
  EXPECT_EQ(run_nested(priors, log_l, s).slices, 4);
  s.slices_per_dimension = 1.0;
  EXPECT_EQ(run_nested(priors, log_l, s).slices, 3);
  s.slices_per_dimension = 2.5;  // round(7.5)
  EXPECT_EQ(run_nested(priors, log_l, s).slices, 8);
  s.slices_per_dimension = 0.1;  // at least one
  EXPECT_EQ(run_nested(priors, log_l, s).slices, 1);
}

struct SimulatedKill {};

TEST(SamplerNested, KilledRunResumesFromItsCheckpointToTheSameResult) {
  testing::ScratchDir dir;
  const std::vector<double> mu = {0.5, -0.5, 1.0}, sigma = {0.3, 0.6, 1.0};
  const std::vector<Prior> priors(3, Prior::uniform(-5, 5));
  auto log_l = [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); };
  for (const Method method : {Method::kUniform, Method::kSlice, Method::kAuto}) {
    Settings s = quick_settings(50, method);
    s.threads = 2;
    s.slices = 4;
    const Result reference = run_nested(priors, log_l, s);
    s.checkpoint_path = dir.file("run.ckpt");
    s.checkpoint_iterations = 37;
    s.checkpoint_seconds = 1e9;
    std::atomic<std::int64_t> calls{0};
    const std::int64_t kill_at = reference.calls / 2;
    auto dying = [&](const std::vector<double>& t) {
      if (++calls == kill_at) throw SimulatedKill{};
      return log_l(t);
    };
    EXPECT_THROW(run_nested(priors, dying, s), SimulatedKill);
    ASSERT_TRUE(std::filesystem::exists(s.checkpoint_path));
    const Result resumed = run_nested(priors, log_l, s);
    EXPECT_EQ(resumed.log_z, reference.log_z);
    EXPECT_EQ(resumed.samples, reference.samples);
    EXPECT_EQ(resumed.calls, reference.calls);
    EXPECT_EQ(resumed.log_z_err, reference.log_z_err);
    EXPECT_EQ(resumed.insertion.counts(), reference.insertion.counts());  // carried by the checkpoint
    EXPECT_FALSE(resumed.insertion_partial);
    EXPECT_FALSE(std::filesystem::exists(s.checkpoint_path));  // removed when finished
  }
}

TEST(SamplerNested, AVersion3CheckpointResumesWithPartialInsertionIndices) {
  // A checkpoint written before the insertion indices (version 3: the same bytes without the
  // trailing partial flag and K counts, nor version 5's initial-volume variance) still resumes; the indices then cover only the
  // iterations after the resume, and the result says so.
  testing::ScratchDir dir;
  const std::vector<double> mu = {0.5, -0.5}, sigma = {0.3, 0.6};
  const std::vector<Prior> priors(2, Prior::uniform(-5, 5));
  auto log_l = [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); };
  Settings s = quick_settings(40, Method::kUniform);
  const Result reference = run_nested(priors, log_l, s);
  s.checkpoint_path = dir.file("run.ckpt");
  s.checkpoint_iterations = 50;
  s.checkpoint_seconds = 1e9;
  std::int64_t calls = 0;
  auto dying = [&](const std::vector<double>& t) {
    if (++calls == reference.calls / 2) throw SimulatedKill{};
    return log_l(t);
  };
  EXPECT_THROW(run_nested(priors, dying, s), SimulatedKill);
  std::ifstream in(s.checkpoint_path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::size_t version_offset = std::string("sublens-nested-checkpoint").size();
  std::int64_t version = 0;
  std::memcpy(&version, bytes.data() + version_offset, sizeof version);
  ASSERT_EQ(version, 6);
  version = 3;
  std::memcpy(bytes.data() + version_offset, &version, sizeof version);
  // Version 6's caller counters (partial flag, count 0), 5's variance, 4's flag and counts.
  bytes.resize(bytes.size() - sizeof(std::int64_t) * 2 - sizeof(double) - sizeof(std::int64_t) * (1 + 40));
  io::write_text_atomic(s.checkpoint_path, bytes);
  const Result resumed = run_nested(priors, log_l, s);
  EXPECT_EQ(resumed.log_z, reference.log_z);  // the run itself is unchanged
  EXPECT_TRUE(resumed.insertion_partial);
  EXPECT_GT(resumed.insertion.total(), 0);
  EXPECT_LT(resumed.insertion.total(), reference.insertion.total());
  EXPECT_EQ(resumed.summary_json({"a", "b"})["insertion_index"]["partial"], true);
  EXPECT_FALSE(reference.summary_json({"a", "b"})["insertion_index"].contains("partial"));
  EXPECT_TRUE(resumed.counters_partial);  // nor had it the caller's counters
  EXPECT_TRUE(resumed.counters_before_resume.empty());
}

// The caller's counters (a likelihood's rejected points, say) survive a kill: the resumed
// session's own count plus Result::counters_before_resume equals the uninterrupted run's.
TEST(SamplerNested, CallerCountersAreCarriedAcrossAResume) {
  testing::ScratchDir dir;
  const std::vector<double> mu = {0.5, -0.5}, sigma = {0.3, 0.6};
  const std::vector<Prior> priors(2, Prior::uniform(-5, 5));
  std::atomic<std::int64_t> rejected{0}, calls{0};
  std::int64_t kill_at = -1;
  auto log_l = [&](const std::vector<double>& t) {
    if (++calls == kill_at) throw SimulatedKill{};
    if (t[0] > 1.0) {  // a deterministic "rejection" rule of the caller's
      ++rejected;
      return -std::numeric_limits<double>::infinity();
    }
    return gaussian_log_l(t, mu, sigma);
  };
  Settings s = quick_settings(40, Method::kSlice);
  s.threads = 2;
  s.counters = [&] { return std::vector<std::int64_t>{rejected.load(), 7}; };
  const Result reference = run_nested(priors, log_l, s);
  const std::int64_t whole_run = rejected.load();
  ASSERT_GT(whole_run, 10);
  EXPECT_TRUE(reference.counters_before_resume.empty());
  EXPECT_FALSE(reference.counters_partial);
  s.checkpoint_path = dir.file("run.ckpt");
  s.checkpoint_iterations = 30;
  s.checkpoint_seconds = 1e9;
  rejected = 0, calls = 0, kill_at = reference.calls / 2;
  EXPECT_THROW(run_nested(priors, log_l, s), SimulatedKill);
  rejected = 0, calls = 0, kill_at = -1;  // a new process: its counters start at zero
  const Result resumed = run_nested(priors, log_l, s);
  EXPECT_EQ(resumed.log_z, reference.log_z);
  ASSERT_EQ(resumed.counters_before_resume.size(), 2u);
  EXPECT_GT(resumed.counters_before_resume[0], 0);
  EXPECT_EQ(resumed.counters_before_resume[0] + rejected.load(), whole_run);
  EXPECT_EQ(resumed.counters_before_resume[1], 7);  // the killed session's own 7
  EXPECT_FALSE(resumed.counters_partial);
}

TEST(SamplerNested, CheckpointOfAnotherConfigurationIsRefused) {
  testing::ScratchDir dir;
  const std::vector<Prior> priors(2, Prior::uniform(-5, 5));
  auto log_l = [](const std::vector<double>& t) { return -0.5 * (t[0] * t[0] + t[1] * t[1]); };
  Settings s = quick_settings(30, Method::kUniform);
  s.checkpoint_path = dir.file("run.ckpt");
  s.checkpoint_iterations = 10;
  s.keep_checkpoint = true;
  run_nested(priors, log_l, s);
  s.seed = 5;
  EXPECT_THROW(run_nested(priors, log_l, s), StaleCheckpoint);
  // Asked to, a run moves a stale checkpoint aside and gives the fresh run's result.
  Settings fresh = s;
  fresh.checkpoint_path = dir.file("fresh.ckpt");
  const Result reference = run_nested(priors, log_l, fresh);
  s.replace_stale_checkpoint = true;
  const Result replaced = run_nested(priors, log_l, s);
  EXPECT_EQ(replaced.log_z, reference.log_z);
  EXPECT_EQ(replaced.calls, reference.calls);
  EXPECT_TRUE(std::filesystem::exists(s.checkpoint_path + ".stale"));
  // A corrupt file is never "stale": it stays an error.
  io::write_text_atomic(s.checkpoint_path, "garbage");
  EXPECT_THROW(run_nested(priors, log_l, s), core::DataError);
  try {
    run_nested(priors, log_l, s);
  } catch (const StaleCheckpoint&) {
    ADD_FAILURE() << "a corrupt checkpoint was taken for a stale one";
  } catch (const core::DataError&) {
  }
}

TEST(SamplerNested, WritesSamplesFitsAndSummaryJson) {
  testing::ScratchDir dir;
  const std::vector<Prior> priors = {Prior::uniform(-5, 5), Prior::gaussian(0, 2, -4, 4)};
  const Result r = run_nested(
      priors, [](const std::vector<double>& t) { return -0.5 * (t[0] * t[0] + t[1] * t[1]); },
      quick_settings(40, Method::kUniform));
  const io::Json json = r.summary_json({"a", "b"});
  for (const char* key : {"log_z", "log_z_err", "max_log_likelihood", "max_likelihood", "posterior",
                          "calls", "wall_s", "termination"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  EXPECT_EQ(json["posterior"]["b"]["prior"]["gaussian"][1], 2.0);
  const char* argv[] = {"test"};
  r.write_samples_fits(dir.file("s.fits"), io::Provenance::for_tool("test", 1, argv), {"a", "b"});
  io::FitsReader reader(dir.file("s.fits"));
  const io::Table table = reader.read_table("SAMPLES", {"WEIGHT", "LOG_L", "a", "b"});
  EXPECT_EQ(table.rows(), r.samples.size());
  const io::Table equal = reader.read_table("EQUAL_WEIGHT", {"a", "b"});
  EXPECT_EQ(equal.rows(), r.samples.size());
  EXPECT_NEAR(*reader.keyword_double("SAMPLES", "LOGZ"), r.log_z, 1e-12);
}

TEST(SamplerEllipsoid, BoundingEllipsoidHoldsItsPointsAndSplitsSeparatedClusters) {
  Random random(3, StreamPurpose::kBound, 0);
  const int d = 3, n = 200;
  Matrix points(d, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < d; ++i) points(i, j) = 0.02 * random.normal() + (i == 0 && j % 2 ? 0.8 : 0.2);
  }
  const Ellipsoid one = bounding_ellipsoid(points);
  for (int j = 0; j < n; ++j) EXPECT_LT(one.distance2(points.col(j)), 1.0);
  const Bound bound = bound_live_points(points, BoundSettings{});
  EXPECT_GE(bound.ellipsoids().size(), 2u);
  EXPECT_LT(bound.log_volume_sum(), one.log_volume() - 2.0);
  // Uniform draws: the fraction inside the half-size ellipsoid is 0.5^d.
  int inside = 0;
  const int draws = 20000;
  const Ellipsoid half = one.scaled(0.5);
  for (int k = 0; k < draws; ++k) inside += half.contains(one.sample(random)) ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(inside) / draws, std::pow(0.5, d), 0.01);
  // Volume of a unit sphere in 3-D.
  EXPECT_NEAR(std::exp(log_unit_ball_volume(3)), 4.0 / 3.0 * M_PI, 1e-12);
}

}  // namespace
}  // namespace sublens::sampler

namespace sublens::sampler {
namespace {

TEST(SamplerNested, HybridMethodHandlesCurvedAndMultiModalProblems) {
  // 2-D Rosenbrock banana (truth by quadrature here: int exp(-(1-x)^2) sqrt(pi)/10 dx over
  // the box is pi/10 to < 1e-9) and a 4-D two-mode Gaussian mixture (truth: -4 ln 10).
  const std::vector<Prior> banana_priors = {Prior::uniform(-5, 5), Prior::uniform(-5, 30)};
  Settings s = quick_settings(100, Method::kAuto);
  const Result banana = run_nested(
      banana_priors,
      [](const std::vector<double>& t) {
        return -(1 - t[0]) * (1 - t[0]) - 100 * (t[1] - t[0] * t[0]) * (t[1] - t[0] * t[0]);
      },
      s);
  const double banana_truth = std::log(M_PI / 10) - std::log(350.0);
  EXPECT_TRUE(EvidenceAgrees(banana, banana_truth, 0.05));
  EXPECT_EQ(banana.method, "hybrid");

  const int d = 4;
  const std::vector<Prior> priors(d, Prior::uniform(-5, 5));
  auto mixture = [&](const std::vector<double>& t) {
    double a = 0, b = 0;
    for (int i = 0; i < d; ++i) {
      const double c = i == 0 ? 2.5 : 0.0;
      a += (t[i] - c) * (t[i] - c) / (2 * 0.25);
      b += (t[i] + c) * (t[i] + c) / (2 * 0.25);
    }
    const double norm = -0.5 * d * std::log(2 * M_PI * 0.25);
    return norm + std::log(0.5 * std::exp(-a) + 0.5 * std::exp(-b));
  };
  s.live_points = 150;
  const Result modes = run_nested(priors, mixture, s);
  EXPECT_TRUE(EvidenceAgrees(modes, -d * std::log(10.0), 0.05));
  // Both modes carry half the posterior.
  double right = 0;
  for (std::size_t i = 0; i < modes.samples.size(); ++i) {
    if (modes.samples[i][0] > 0) right += std::exp(modes.log_weight[i]);
  }
  EXPECT_NEAR(right, 0.5, 0.1);
}

}  // namespace
}  // namespace sublens::sampler

#include "sampler/cluster.hpp"
#include "sampler/test_problems.hpp"

namespace sublens::sampler {
namespace {

TEST(SamplerCluster, EllipsoidSeparationIsOneWhereTheEllipsoidsTouch) {
  // Two spheres of radii 1 and 2 whose centres are r apart touch at r = 3 (separation 1);
  // 1-D intervals: (r / (r_a + r_b))^2 exactly (Alfano & Greer's function at its maximum).
  for (const double r : {1.0, 3.0, 6.0}) {
    const Ellipsoid a(Vector::Zero(3), Matrix::Identity(3, 3));
    Vector centre = Vector::Zero(3);
    centre[1] = r;
    const Ellipsoid b(centre, 4.0 * Matrix::Identity(3, 3));
    EXPECT_NEAR(ellipsoid_separation(a, b), r * r / 9.0, 1e-6) << r;
  }
  // A long thin ellipsoid beside a sphere: disjoint though each holds the other's axis line.
  Matrix thin = Matrix::Identity(2, 2);
  thin(0, 0) = 100.0;
  thin(1, 1) = 0.01;
  Vector up = Vector::Zero(2);
  up[1] = 1.5;
  EXPECT_GT(ellipsoid_separation(Ellipsoid(Vector::Zero(2), thin), Ellipsoid(up, Matrix::Identity(2, 2))), 1.0);
  up[1] = 0.5;
  EXPECT_LT(ellipsoid_separation(Ellipsoid(Vector::Zero(2), thin), Ellipsoid(up, Matrix::Identity(2, 2))), 1.0);
}

TEST(SamplerCluster, FindsSeparatedGroupsAndKeepsOneGaussianWhole) {
  const int d = 12, n = 60;
  Random random(7, StreamPurpose::kChain, 0);
  // One correlated Gaussian cloud (rho 0.9 between the first two axes): one cluster.
  Matrix one(d, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < d; ++i) one(i, j) = 0.5 + 0.02 * random.normal();
    one(1, j) = 0.5 + 0.9 * (one(0, j) - 0.5) + 0.02 * std::sqrt(1 - 0.81) * random.normal();
  }
  Random cluster_random(1, StreamPurpose::kCluster, 0);
  for (int label : find_clusters(one, ClusterSettings{}, cluster_random)) EXPECT_EQ(label, 0);
  // Two clouds 0.3 apart along axis 3 (15 of their widths), 20 and 40 points.
  Matrix two = one;
  for (int j = 0; j < 20; ++j) two(3, j) += 0.3;
  const std::vector<int> labels = find_clusters(two, ClusterSettings{}, cluster_random);
  for (int j = 0; j < n; ++j) EXPECT_EQ(labels[static_cast<std::size_t>(j)], j < 20 ? 0 : 1) << j;
}

// Two separated 10-D Gaussians of unequal width and weight (test_problems.hpp; analytic
// truths ln Z = -10 ln 12, weight 0.4 at x_1 < 0). The contour joins the modes until
// ln X ~ -11, when the narrow one holds ~10-25 of 100 live points; clustering then tracks
// each mode's volume. Measured (slice, one slice per parameter, dlogz 0.5), ln Z - truth and
// weight: 400 live points, seeds 1-3, clustering -0.39, -0.40, -0.33 (errors ~0.2) and
// 0.57, 0.55, 0.50; without it -0.10, -0.64, -0.74 and 0.48, 0.70, 0.56. At 100 live points
// both lose the narrow mode in some seeds (weight 1), so this runs at 400; the weights come
// out high by ~0.15 because the volumes are handed over in proportion to the live points
// each lobe held when the contour split, which already drifted (hence the 0.2 tolerance).
TEST(SamplerNested, ClusteringGetsTheEvidenceAndModeWeightsOfTwoUnequalGaussians) {
  const TestProblem problem = make_test_problem("gaussian-pair", 10);
  Settings s = quick_settings(400, Method::kSlice);
  s.clustering = true;
  s.slices_per_dimension = 1.0;
  s.dlogz = 0.5;
  const Result r = run_nested(problem.priors, problem.log_likelihood, s);
  EXPECT_GE(r.max_clusters, 2);
  EXPECT_TRUE(EvidenceAgrees(r, problem.truth, 0.2));
  double left = 0.0;
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    if (r.samples[i][0] < 0.0) left += std::exp(r.log_weight[i]);
  }
  EXPECT_NEAR(left, problem.mode_weight, 0.2);
}

// The per-cluster bookkeeping held to one cluster (max_clusters 1) repeats the plain run
// exactly. (Left free, find_clusters split this 3-D Gaussian once: ln Z -6.81588 against
// -6.81637, a spurious split that costs nothing here.)
TEST(SamplerNested, ClusteringBookkeepingWithOneClusterIsThePlainSamplerBitForBit) {
  const std::vector<double> mu = {0.5, -0.5, 1.0}, sigma = {0.3, 0.6, 1.0};
  const std::vector<Prior> priors(3, Prior::uniform(-5, 5));
  auto log_l = [&](const std::vector<double>& t) { return gaussian_log_l(t, mu, sigma); };
  for (const Method method : {Method::kUniform, Method::kSlice}) {
    Settings s = quick_settings(50, method);
    s.slices = 4;
    const Result plain = run_nested(priors, log_l, s);
    s.clustering = true;
    s.cluster.max_clusters = 1;
    const Result clustered = run_nested(priors, log_l, s);
    EXPECT_EQ(clustered.max_clusters, 1);
    EXPECT_EQ(clustered.log_z, plain.log_z);
    EXPECT_EQ(clustered.samples, plain.samples);
    EXPECT_EQ(clustered.calls, plain.calls);
  }
}

TEST(SamplerNested, ClusteredRunResumesFromItsCheckpointToTheSameResult) {
  testing::ScratchDir dir;
  const TestProblem problem = make_test_problem("gaussian-pair", 4);
  Settings s = quick_settings(60, Method::kSlice);
  s.clustering = true;
  s.slices = 4;
  s.dlogz = 0.5;
  const Result reference = run_nested(problem.priors, problem.log_likelihood, s);
  EXPECT_GE(reference.max_clusters, 2);
  s.checkpoint_path = dir.file("run.ckpt");
  s.checkpoint_iterations = 37;
  s.checkpoint_seconds = 1e9;
  std::int64_t calls = 0;
  auto dying = [&](const std::vector<double>& t) {
    if (++calls == reference.calls * 3 / 4) throw SimulatedKill{};
    return problem.log_likelihood(t);
  };
  EXPECT_THROW(run_nested(problem.priors, dying, s), SimulatedKill);
  const Result resumed = run_nested(problem.priors, problem.log_likelihood, s);
  EXPECT_EQ(resumed.log_z, reference.log_z);
  EXPECT_EQ(resumed.samples, reference.samples);
  EXPECT_EQ(resumed.calls, reference.calls);
}

}  // namespace
}  // namespace sublens::sampler
