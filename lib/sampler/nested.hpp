// Static nested sampling (Skilling 2006) with dynesty's bookkeeping (notes/samplers.md §3.1),
// multi-ellipsoid bounds (§3.2), uniform or slice proposals (§3.3) and parallel independent
// chains at the current threshold (§3.4, PolyChord's scheme).
//
// Loop: kill the worst live point (ln X shrinks by ln((K+1)/K), or linearly across a plateau
// of equal ln L), give it its trapezoid weight, replace it by a proposal with ln L above it.
// Parallel: `threads` chains start together at the same threshold, each with its own random
// stream; results are taken in chain order, and one is accepted only if it beats the
// threshold *at the time it is taken* (the threshold may have risen), so every accepted point
// is a draw from the current constrained prior. Stop when ln(Z + L_max X) - ln Z < dlogz,
// then add the live points with ln X_j = ln X + ln(1 - j/(K+1)).
//
// Reproducible: every random number comes from (seed, purpose, counter) streams, so the same
// seed and thread count give the same run, and a checkpoint (written atomically between
// batches) resumes to the same result, bit for bit, as an uninterrupted run.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/json.hpp"
#include "io/provenance.hpp"
#include "sampler/cluster.hpp"
#include "sampler/ellipsoid.hpp"
#include "sampler/ensemble.hpp"
#include "sampler/insertion.hpp"
#include "sampler/prior.hpp"
#include "sampler/proposal.hpp"

namespace sublens::sampler {

// kAuto is the hybrid described at Settings::hybrid_uniform_calls_per_slice.
enum class Method { kAuto, kUniform, kSlice, kWalk };
std::string method_name(Method method);
Method parse_method(const std::string& name);  // "auto", "uniform", "slice", "walk"
SliceBracket parse_slice_bracket(const std::string& name);  // "chord", "stepping-out"
std::string slice_bracket_name(SliceBracket bracket);

// A checkpoint written by another configuration (Settings::replace_stale_checkpoint).
class StaleCheckpoint : public core::DataError {
 public:
  using core::DataError::DataError;
};

struct Settings {
  int live_points = 50;  // K
  double dlogz = 0.1;    // stop when the live points could add less than this to ln Z
  int threads = 1;       // parallel chains (and threads) per batch
  std::uint64_t seed = 1;
  Method method = Method::kAuto;
  // auto ("hybrid"): at every bound rebuild, choose uniform sampling in the bootstrap-
  // expanded ellipsoids when its expected calls per new point, V_bound / X, are below
  // hybrid_uniform_calls_per_slice * slices (a slice costs ~3 calls, so uniform is then the
  // cheaper), and slice sampling otherwise (curved, thin or multi-modal contours, and high d
  // where the ellipsoids stop covering the contour tightly).
  double hybrid_uniform_calls_per_slice = 2.0;
  // ... and only up to this many free parameters: above it the bootstrap-expanded ellipsoids
  // stopped covering thin contours (20-D shells: +0.65, +0.81, +0.00 nats over three seeds
  // with uniform draws allowed, +0.24, +0.20 slicing only).
  int hybrid_uniform_max_dim = 12;
  // Slice moves per new point; 0 = auto (see auto_slices()). For the walk method: the random
  // walk's steps per new point (0 = 5, as the paper's software).
  int slices = 0;
  // When this is > 0 (it overrides slices): slices = max(1, round(this * d)) for d free
  // parameters. One per parameter calibrates the posteriors of the 17-18-parameter smooth
  // fits (scripts/injection-recovery.sh: every truth inside its 99% interval), where 5 left
  // the live points correlated and the intervals too narrow.
  double slices_per_dimension = 0.0;
  // The walk method's target acceptance fraction (dynesty's facc; the paper's software 0.2).
  double walk_acceptance = 0.2;
  // Bound used by slice chains: every ellipsoid's volume times this (axes by its 1/d power).
  double slice_enlarge = 1.25;
  // Bootstrap resamples for the uniform method's expansion factor (dynesty 'unif': 5).
  int bootstraps = 5;
  // The first bound is built once there were >= first_bound_calls_ratio * K calls and the
  // cube's acceptance fell below first_bound_efficiency (dynesty: 2K calls, 10%).
  double first_bound_calls_ratio = 2.0;
  double first_bound_efficiency = 0.10;
  // The bound is rebuilt every this many iterations; 0 = auto, max(1, K/10).
  int bound_update_iterations = 0;
  BoundSettings bound;
  // Per-cluster volumes (PolyChord's clustering, Handley, Hobson & Lasenby 2015b; the
  // clusters from sampler/cluster.hpp at every bound rebuild): each cluster keeps its own
  // ln X (shrinking by n_c / (n_c + 1) when one of its n_c live points dies; a re-clustering
  // hands every old cluster's X to the new ones in proportion to its points), its own bound
  // for the chains, and a new point is born in a cluster drawn with probability proportional
  // to its X, so separated modes keep the live points their volumes call for instead of
  // drifting into one (a chain started from a random live point makes the modes' shares a
  // neutral random walk). With one cluster it is the plain sampler, bit for bit.
  bool clustering = false;
  ClusterSettings cluster;
  SliceSettings slice;  // slices is filled from `slices`
  // Posterior refinement after the run (sampler/ensemble.hpp; off when ensemble.steps is 0):
  // an affine-invariant ensemble started from the equal-weight samples, whose kept positions
  // then give the posterior summary and the EQUAL_WEIGHT table; ln Z stays the nested run's.
  EnsembleSettings ensemble;
  // When no initial live point has a finite ln L, up to this many prior draws per live point
  // in all look for K that have, before the run gives up (the prior volume is corrected for
  // the draws).
  int initial_draws_per_live_point = 1000;
  // Give up a single proposal after this many draws (uniform/cube rejection).
  std::int64_t max_draws_per_proposal = 1000000;
  // Optional limits (0 = none); the result's termination says which one stopped the run.
  std::int64_t max_calls = 0;
  std::int64_t max_iterations = 0;
  // A run that made this many likelihood calls since its last new live point ends with
  // termination "stalled" (a warning on stderr, quiet or not) instead of trying for ever: the
  // constrained region has become thinner than its chains resolve (a needle-like posterior,
  // or too few live points for the bound; a user's galaxy on the tiny pipelines made 31 M
  // calls at one iteration). A healthy run makes ~3 calls per slice, ~50 per new point at
  // 18 parameters, so the default is ~2000 times that. 0 = no limit. Runs that never reach it
  // are unchanged.
  std::int64_t max_calls_per_new_point = 100000;
  // Checkpoint (empty = none): written atomically every checkpoint_seconds of wall time or
  // every checkpoint_iterations iterations (0 = by time only). An existing file from the
  // same configuration is resumed; it is deleted when the run finishes unless kept.
  std::string checkpoint_path;
  double checkpoint_seconds = 60.0;
  std::int64_t checkpoint_iterations = 0;
  bool keep_checkpoint = false;
  // A checkpoint of another configuration (other priors, live points, seed...) is an error
  // unless this is set: it is then moved aside to <path>.stale (a message on stderr) and the
  // run starts afresh. The pipeline's searches set it: a search reruns only when its inputs
  // changed, and then its old checkpoint can never be resumed.
  bool replace_stale_checkpoint = false;
  // Progress on stderr every progress_seconds unless quiet; lines start with label.
  bool quiet = false;
  std::string label = "sampler";
  double progress_seconds = 5.0;
  // Realisations of strand bootstrap + volume jitter for the reported ln Z error.
  int error_realisations = 64;
  // The caller's own running totals (e.g. the likelihood's rejected points), kept across a
  // resume: called when a checkpoint is written (between batches, no call in flight) for its
  // counts since this session began; the checkpoint stores them added to those it resumed
  // with, and a resumed run reports those in Result::counters_before_resume.
  std::function<std::vector<std::int64_t>()> counters;
};

// Slice moves per new point when Settings::slices is 0.
int auto_slices(int free_dim);

struct ParameterSummary {
  std::string name;
  bool fixed = false;
  double median = 0.0, lower_68 = 0.0, upper_68 = 0.0, lower_99 = 0.0, upper_99 = 0.0;
  double mean = 0.0, sd = 0.0;
};

struct Result {
  std::vector<Prior> priors;  // every parameter, fixed ones included
  int free_dim = 0;
  // The dead points then the final live points, in the order of the run (ln L ascending).
  std::vector<std::vector<double>> samples;  // physical values of every parameter
  std::vector<double> log_likelihood;
  std::vector<double> log_volume;   // ln X at each sample
  std::vector<double> log_weight;   // ln of the normalised posterior weight (sums to 1)
  std::vector<int> slot;            // live slot the sample occupied (its strand)
  std::vector<std::size_t> equal_weight;  // indices of an equal-weight resampling

  double log_z = 0.0;
  double log_z_err = 0.0;              // std of the strand-bootstrap + jitter realisations
  double log_z_err_information = 0.0;  // Skilling's sqrt(H / K)-like running estimate
  double information = 0.0;            // H in nats
  double max_log_likelihood = 0.0;
  std::vector<double> max_likelihood;  // physical values of every parameter
  double effective_sample_size = 0.0;  // Kish
  std::int64_t calls = 0;              // likelihood evaluations (initial live points included)
  std::int64_t iterations = 0;         // dead points before the live points were added
  std::int64_t failed_chains = 0;      // proposals that never moved (dropped, calls counted)
  std::int64_t stale_proposals = 0;    // parallel results below the risen threshold (dropped)
  std::int64_t uniform_points = 0;     // accepted points drawn uniformly from the bound
  int clusters = 1;                    // clusters at the end (clustering), else 1
  int max_clusters = 1;                // the most clusters at any time
  double wall_seconds = 0.0;           // including time before a resume
  std::string termination;             // "dlogz", "max_calls", "max_iterations", "plateau", "stalled"
  int live_points = 0;
  int threads = 1;
  std::string method;
  int slices = 0;
  // The new points' insertion indices among the live points and their KS test against
  // uniform (sampler/insertion.hpp): a check of the proposals that needs no known answer.
  // Partial: the run resumed from a checkpoint that predates them (counts after the resume).
  InsertionIndexTest insertion;
  bool insertion_partial = false;
  // Settings::counters' totals before the resume (empty for a run that started afresh): add
  // this session's counts for the whole run's. Partial: a checkpoint on the way predates
  // them (version < 6), so the totals miss the sessions before it.
  std::vector<std::int64_t> counters_before_resume;
  bool counters_partial = false;
  std::uint64_t seed = 0;
  double dlogz = 0.0;
  // The ensemble refinement (Settings::ensemble), when it ran: its kept positions (physical
  // values of every parameter, equal weights) and their ln L replace the weighted nested
  // samples in summarise(), posterior_mean_log_likelihood() and the EQUAL_WEIGHT table.
  std::vector<std::vector<double>> ensemble_samples;
  std::vector<double> ensemble_log_likelihood;
  std::int64_t ensemble_calls = 0;  // also counted in calls
  double ensemble_acceptance = 0.0;
  int ensemble_walkers = 0, ensemble_steps = 0;

  // Median, 68% and 99% central intervals, mean, sd of every parameter (weighted).
  std::vector<ParameterSummary> summarise(const std::vector<std::string>& names) const;
  // E_post[ln L], the posterior-weighted mean of ln L: a posterior's width in likelihood
  // (max ln L - d/2 for a d-dimensional Gaussian), too high when the live points are correlated.
  double posterior_mean_log_likelihood() const;
  // The ensemble refinement's walkers, steps, kept positions, calls and acceptance.
  io::Json ensemble_json() const;
  // A JSON object (no schema; embed it in the caller's document): ln Z, errors, maximum
  // likelihood point, posterior summary and priors by name, calls, wall time, termination.
  io::Json summary_json(const std::vector<std::string>& names) const;
  // FITS file (atomic) with tables SAMPLES (WEIGHT, LOG_WEIGHT, LOG_L, LOG_X, one column per
  // parameter) and EQUAL_WEIGHT (LOG_L and the parameters).
  void write_samples_fits(const std::string& path, const io::Provenance& provenance,
                          const std::vector<std::string>& names) const;
};

// The likelihood gets every parameter (fixed ones at their values), in the order of priors.
// It must be thread-safe when threads > 1; -inf, NaN or a thrown core::NumericalError mean
// the point is rejected.
using LogLikelihood = std::function<double(const std::vector<double>& theta)>;

Result run_nested(const std::vector<Prior>& priors, const LogLikelihood& log_likelihood,
                  const Settings& settings);

}  // namespace sublens::sampler
