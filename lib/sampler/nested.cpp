#include "sampler/nested.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "sampler/insertion.hpp"
#include "sampler/integrator.hpp"

namespace sublens::sampler {

std::string method_name(Method method) {
  switch (method) {
    case Method::kAuto:
      return "auto";
    case Method::kUniform:
      return "uniform";
    case Method::kSlice:
      return "slice";
    case Method::kWalk:
      return "walk";
  }
  return "auto";
}

Method parse_method(const std::string& name) {
  if (name == "auto") return Method::kAuto;
  if (name == "uniform") return Method::kUniform;
  if (name == "slice") return Method::kSlice;
  if (name == "walk") return Method::kWalk;
  throw core::InputError(core::Location{"", "method"}, "unknown sampling method",
                         "\"" + name + "\"", "auto, uniform, slice or walk");
}

SliceBracket parse_slice_bracket(const std::string& name) {
  if (name == "chord") return SliceBracket::kChord;
  if (name == "stepping-out") return SliceBracket::kSteppingOut;
  throw core::InputError(core::Location{"", "slice_bracket"}, "unknown slice bracket", "\"" + name + "\"",
                         "chord or stepping-out");
}

std::string slice_bracket_name(SliceBracket bracket) {
  return bracket == SliceBracket::kSteppingOut ? "stepping-out" : "chord";
}

// Twice the dimension (at least 5): on 10-D Rosenbrock pairs with 400 live points, d slices
// left a -2 nat bias while 2d gave -0.42, -0.49, -0.02 over three seeds
// (results/bench/sampler-table.md); PolyChord recommends 2-5 d for evidences.
int auto_slices(int free_dim) { return std::max(5, 2 * free_dim); }

namespace {

using Clock = std::chrono::steady_clock;

struct DeadPoint {
  Vector unit;
  double log_likelihood;
  double log_volume;
  double log_weight;
  int slot;
};

// Everything a checkpoint must hold to continue the run exactly.
struct RunState {
  std::vector<Vector> live_unit;
  std::vector<double> live_log_likelihood;
  std::vector<DeadPoint> dead;
  Integrator::State integral = Integrator().state();
  std::int64_t calls = 0;
  std::int64_t iterations = 0;
  std::uint64_t chains_started = 0;  // the stream counter of the chains
  std::uint64_t bounds_built = 0;    // the stream counter of the bound bootstraps
  std::int64_t iteration_of_bound = 0;
  bool bounded = false;
  std::int64_t plateau_left = 0;
  double plateau_log_dvol = 0.0;
  std::int64_t failed_chains = 0;
  std::int64_t stale_proposals = 0;
  double wall_before = 0.0;  // seconds spent before this session
  std::vector<Ellipsoid> bound;          // for slice chains (enlarged by slice_enlarge)
  std::vector<Ellipsoid> uniform_bound;  // for uniform draws (bootstrap-expanded)
  bool use_uniform = false;              // the hybrid's choice for this bound period
  std::int64_t uniform_points = 0;
  double walk_scale = 1.0;  // the walk method's adapted step scale
  // Var ln X0 when the initial live points needed more prior draws (Settings::
  // initial_draws_per_live_point): ~1 / n for n finite points among them; added to ln Z's.
  double initial_log_volume_variance = 0.0;
  // Insertion indices of the new points (sampler/insertion.hpp); partial when the run was
  // resumed from a checkpoint written before they were recorded.
  InsertionIndexTest insertion;
  bool insertion_partial = false;
  // Clustering (Settings::clustering; empty otherwise): each live point's cluster, each
  // cluster's ln X and bounds (slice and uniform), the most clusters seen.
  std::vector<int> live_cluster;
  std::vector<double> cluster_log_volume;
  std::vector<std::vector<Ellipsoid>> cluster_bound, cluster_uniform_bound;
  std::int64_t max_clusters = 1;
  // Settings::counters as of the checkpoint this session resumed from (their values before
  // it); partial when that checkpoint, or one before it, predates them (version < 6).
  std::vector<std::int64_t> counters_before;
  bool counters_partial = false;
};

// ---- checkpoint file: a small binary format (exact doubles), magic + version + a
// fingerprint of the configuration, then the state. Written with io::write_text_atomic.
constexpr char kMagic[] = "sublens-nested-checkpoint";
constexpr std::int64_t kCheckpointVersion = 6;

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_vector(const Vector& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) put(v[i]);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(std::string bytes, std::string file) : bytes_(std::move(bytes)), file_(std::move(file)) {}
  template <typename T>
  T get() {
    if (offset_ + sizeof(T) > bytes_.size()) {
      throw core::DataError(core::Location{file_, {}}, "checkpoint file is truncated",
                            std::to_string(bytes_.size()) + " bytes");
    }
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  Vector get_vector(int dim) {
    Vector v(dim);
    for (int i = 0; i < dim; ++i) v[i] = get<double>();
    return v;
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  std::string bytes_;
  std::string file_;
  std::size_t offset_ = 0;
};

struct Fingerprint {
  std::int64_t live_points, free_dim, total_dim, threads, method, slices;
  std::uint64_t seed;
  double dlogz;
  std::vector<double> prior_probe;  // from_unit at fixed points: different priors differ
};

Fingerprint fingerprint_of(const std::vector<Prior>& priors, const Settings& settings,
                           int free_dim, Method method, int slices) {
  // The method slot also records whether clustering is on.
  Fingerprint f{settings.live_points, free_dim, static_cast<std::int64_t>(priors.size()),
                settings.threads, static_cast<std::int64_t>(method) + (settings.clustering ? 16 : 0),
                slices, settings.seed,
                settings.dlogz, {}};
  for (const auto& prior : priors) {
    f.prior_probe.push_back(static_cast<double>(prior.kind));
    f.prior_probe.push_back(prior.from_unit(0.25));
    f.prior_probe.push_back(prior.from_unit(0.75));
  }
  return f;
}

void write_checkpoint(const std::string& path, const Fingerprint& f, const RunState& s,
                      double wall_now, const std::vector<std::int64_t>& counters) {
  Writer w;
  for (char c : std::string(kMagic)) w.put(c);
  w.put(kCheckpointVersion);
  w.put(f.live_points); w.put(f.free_dim); w.put(f.total_dim); w.put(f.threads);
  w.put(f.method); w.put(f.slices); w.put(f.seed); w.put(f.dlogz);
  w.put(static_cast<std::int64_t>(f.prior_probe.size()));
  for (double p : f.prior_probe) w.put(p);
  const int d = static_cast<int>(f.free_dim);
  for (std::size_t k = 0; k < s.live_unit.size(); ++k) {
    w.put_vector(s.live_unit[k]);
    w.put(s.live_log_likelihood[k]);
  }
  w.put(static_cast<std::int64_t>(s.dead.size()));
  for (const auto& p : s.dead) {
    w.put_vector(p.unit);
    w.put(p.log_likelihood); w.put(p.log_volume); w.put(p.log_weight);
    w.put(static_cast<std::int64_t>(p.slot));
  }
  w.put(s.integral.log_z); w.put(s.integral.information); w.put(s.integral.log_z_variance);
  w.put(s.integral.log_volume); w.put(s.integral.last_log_likelihood);
  w.put(s.calls); w.put(s.iterations); w.put(s.chains_started); w.put(s.bounds_built);
  w.put(s.iteration_of_bound); w.put(static_cast<std::int64_t>(s.bounded));
  w.put(s.plateau_left); w.put(s.plateau_log_dvol);
  w.put(s.failed_chains); w.put(s.stale_proposals);
  w.put(wall_now);
  for (const auto* list : {&s.bound, &s.uniform_bound}) {
    w.put(static_cast<std::int64_t>(list->size()));
    for (const auto& e : *list) {
      w.put_vector(e.centre());
      for (int j = 0; j < d; ++j)
        for (int i = 0; i < d; ++i) w.put(e.shape()(i, j));
    }
  }
  w.put(static_cast<std::int64_t>(s.use_uniform));
  w.put(s.uniform_points);
  w.put(static_cast<std::int64_t>(s.live_cluster.size()));
  for (int c : s.live_cluster) w.put(static_cast<std::int64_t>(c));
  w.put(static_cast<std::int64_t>(s.cluster_log_volume.size()));
  for (std::size_t c = 0; c < s.cluster_log_volume.size(); ++c) {
    w.put(s.cluster_log_volume[c]);
    for (const auto* list : {&s.cluster_bound[c], &s.cluster_uniform_bound[c]}) {
      w.put(static_cast<std::int64_t>(list->size()));
      for (const auto& e : *list) {
        w.put_vector(e.centre());
        for (int j = 0; j < d; ++j)
          for (int i = 0; i < d; ++i) w.put(e.shape()(i, j));
      }
    }
  }
  w.put(s.max_clusters);
  w.put(s.walk_scale);
  w.put(static_cast<std::int64_t>(s.insertion_partial));
  for (auto c : s.insertion.counts()) w.put(c);
  w.put(s.initial_log_volume_variance);
  w.put(static_cast<std::int64_t>(s.counters_partial));
  w.put(static_cast<std::int64_t>(counters.size()));
  for (auto c : counters) w.put(c);
  io::write_text_atomic(path, w.bytes());
}

// Reads a checkpoint; DataError when it is not one or belongs to another configuration.
RunState read_checkpoint(const std::string& path, const Fingerprint& expected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(core::Location{path, {}}, "cannot open the checkpoint");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  Reader r(buffer.str(), path);
  std::string magic;
  for (std::size_t i = 0; i < std::strlen(kMagic); ++i) magic += r.get<char>();
  if (magic != kMagic) {
    throw core::DataError(core::Location{path, {}}, "not a nested-sampler checkpoint");
  }
  const auto version = r.get<std::int64_t>();
  // Versions 2 (before clustering), 3 (before the insertion indices), 4 (before the initial
  // volume's variance) and 5 (before the caller's counters) differ only by the missing blocks:
  // still readable, so runs interrupted before the changes resume.
  if (version < 2 || version > kCheckpointVersion) {
    throw core::DataError(core::Location{path, "version"}, "wrong checkpoint version",
                          std::to_string(version), std::to_string(kCheckpointVersion));
  }
  Fingerprint f{};
  f.live_points = r.get<std::int64_t>(); f.free_dim = r.get<std::int64_t>();
  f.total_dim = r.get<std::int64_t>(); f.threads = r.get<std::int64_t>();
  f.method = r.get<std::int64_t>(); f.slices = r.get<std::int64_t>();
  f.seed = r.get<std::uint64_t>(); f.dlogz = r.get<double>();
  const auto probes = r.get<std::int64_t>();
  for (std::int64_t i = 0; i < probes; ++i) f.prior_probe.push_back(r.get<double>());
  const bool same = f.live_points == expected.live_points && f.free_dim == expected.free_dim &&
                    f.total_dim == expected.total_dim && f.threads == expected.threads &&
                    f.method == expected.method && f.slices == expected.slices &&
                    f.seed == expected.seed && f.dlogz == expected.dlogz &&
                    f.prior_probe == expected.prior_probe;
  if (!same) {
    throw StaleCheckpoint(core::Location{path, {}},
                          "the checkpoint belongs to a different run configuration",
                          "K " + std::to_string(f.live_points) + ", " +
                              std::to_string(f.free_dim) + " free parameters, seed " +
                              std::to_string(f.seed) + ", threads " + std::to_string(f.threads),
                          "K " + std::to_string(expected.live_points) + ", " +
                              std::to_string(expected.free_dim) + " free parameters, seed " +
                              std::to_string(expected.seed) + ", threads " +
                              std::to_string(expected.threads) +
                              " and the same priors (delete the checkpoint to start afresh)");
  }
  const int d = static_cast<int>(f.free_dim);
  RunState s;
  for (std::int64_t k = 0; k < f.live_points; ++k) {
    s.live_unit.push_back(r.get_vector(d));
    s.live_log_likelihood.push_back(r.get<double>());
  }
  const auto dead = r.get<std::int64_t>();
  s.dead.reserve(static_cast<std::size_t>(dead));
  for (std::int64_t k = 0; k < dead; ++k) {
    DeadPoint p;
    p.unit = r.get_vector(d);
    p.log_likelihood = r.get<double>(); p.log_volume = r.get<double>();
    p.log_weight = r.get<double>(); p.slot = static_cast<int>(r.get<std::int64_t>());
    s.dead.push_back(std::move(p));
  }
  s.integral.log_z = r.get<double>(); s.integral.information = r.get<double>();
  s.integral.log_z_variance = r.get<double>(); s.integral.log_volume = r.get<double>();
  s.integral.last_log_likelihood = r.get<double>();
  s.calls = r.get<std::int64_t>(); s.iterations = r.get<std::int64_t>();
  s.chains_started = r.get<std::uint64_t>(); s.bounds_built = r.get<std::uint64_t>();
  s.iteration_of_bound = r.get<std::int64_t>(); s.bounded = r.get<std::int64_t>() != 0;
  s.plateau_left = r.get<std::int64_t>(); s.plateau_log_dvol = r.get<double>();
  s.failed_chains = r.get<std::int64_t>(); s.stale_proposals = r.get<std::int64_t>();
  s.wall_before = r.get<double>();
  auto read_ellipsoids = [&](std::vector<Ellipsoid>& list) {
    const auto ellipsoids = r.get<std::int64_t>();
    for (std::int64_t k = 0; k < ellipsoids; ++k) {
      Vector centre = r.get_vector(d);
      Matrix shape(d, d);
      for (int j = 0; j < d; ++j)
        for (int i = 0; i < d; ++i) shape(i, j) = r.get<double>();
      list.emplace_back(std::move(centre), shape);
    }
  };
  read_ellipsoids(s.bound);
  read_ellipsoids(s.uniform_bound);
  s.use_uniform = r.get<std::int64_t>() != 0;
  s.uniform_points = r.get<std::int64_t>();
  const auto labelled = version == 2 ? 0 : r.get<std::int64_t>();
  for (std::int64_t k = 0; k < labelled; ++k) s.live_cluster.push_back(static_cast<int>(r.get<std::int64_t>()));
  const auto clusters = version == 2 ? 0 : r.get<std::int64_t>();
  s.cluster_bound.resize(static_cast<std::size_t>(clusters));
  s.cluster_uniform_bound.resize(static_cast<std::size_t>(clusters));
  for (std::int64_t c = 0; c < clusters; ++c) {
    s.cluster_log_volume.push_back(r.get<double>());
    read_ellipsoids(s.cluster_bound[static_cast<std::size_t>(c)]);
    read_ellipsoids(s.cluster_uniform_bound[static_cast<std::size_t>(c)]);
  }
  s.max_clusters = version == 2 ? 1 : r.get<std::int64_t>();
  s.walk_scale = r.get<double>();
  s.insertion = InsertionIndexTest(static_cast<int>(f.live_points));
  if (version >= 4) {
    s.insertion_partial = r.get<std::int64_t>() != 0;
    for (auto& c : s.insertion.counts()) c = r.get<std::int64_t>();
  } else {
    s.insertion_partial = true;
  }
  if (version >= 5) s.initial_log_volume_variance = r.get<double>();
  if (version >= 6) {
    s.counters_partial = r.get<std::int64_t>() != 0;
    const auto count = r.get<std::int64_t>();
    for (std::int64_t k = 0; k < count; ++k) s.counters_before.push_back(r.get<std::int64_t>());
  } else {
    s.counters_partial = true;
  }
  if (!r.at_end()) throw core::DataError(core::Location{path, {}}, "checkpoint has trailing bytes");
  return s;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  std::ostringstream out;
  const auto total = static_cast<long long>(seconds + 0.5);
  if (total >= 3600) out << total / 3600 << "h" << (total % 3600) / 60 << "m";
  else if (total >= 60) out << total / 60 << "m" << total % 60 << "s";
  else out << total << "s";
  return out.str();
}

}  // namespace

Result run_nested(const std::vector<Prior>& priors, const LogLikelihood& log_likelihood,
                  const Settings& settings) {
  const auto session_start = Clock::now();
  // ---- validate the settings
  const core::Location where{"", "sampler settings"};
  if (settings.live_points < 2) {
    throw core::InputError(where, "too few live points", std::to_string(settings.live_points), ">= 2");
  }
  if (!(settings.dlogz > 0.0)) {
    throw core::InputError(where, "dlogz must be positive", core::to_string_exact(settings.dlogz));
  }
  if (settings.threads < 1) {
    throw core::InputError(where, "threads must be at least 1", std::to_string(settings.threads));
  }
  std::vector<int> free_index;
  for (std::size_t i = 0; i < priors.size(); ++i) {
    if (!priors[i].is_fixed()) free_index.push_back(static_cast<int>(i));
  }
  const int d = static_cast<int>(free_index.size());
  if (d == 0) throw core::InputError(where, "no free parameter to sample", "only fixed priors");
  const int K = settings.live_points;
  const Method method = settings.method;
  // One rejection proposal must not outlast the stall limit (a cube draw on a likelihood
  // that became -inf everywhere would otherwise make max_draws_per_proposal calls first).
  const std::int64_t max_draws_per_proposal =
      settings.max_calls_per_new_point > 0
          ? std::min(settings.max_draws_per_proposal, settings.max_calls_per_new_point)
          : settings.max_draws_per_proposal;
  SliceSettings slice_settings = settings.slice;
  slice_settings.slices = settings.slices_per_dimension > 0.0
                              ? std::max(1, static_cast<int>(std::lround(settings.slices_per_dimension * d)))
                          : settings.slices > 0 ? settings.slices
                                                : auto_slices(d);
  WalkSettings walk_settings;
  walk_settings.walks = settings.slices > 0 || settings.slices_per_dimension > 0.0 ? slice_settings.slices : 5;
  if (method == Method::kWalk) slice_settings.slices = walk_settings.walks;
  const int slices = method != Method::kUniform ? slice_settings.slices : 0;
  const std::int64_t bound_interval =
      settings.bound_update_iterations > 0 ? settings.bound_update_iterations : std::max(1, K / 10);

  // ---- the likelihood on the unit cube
  std::vector<double> fixed_theta(priors.size());
  for (std::size_t i = 0; i < priors.size(); ++i) fixed_theta[i] = priors[i].from_unit(0.5);
  auto to_theta = [&](const Vector& unit) {
    std::vector<double> theta = fixed_theta;
    for (int k = 0; k < d; ++k) {
      theta[static_cast<std::size_t>(free_index[static_cast<std::size_t>(k)])] =
          priors[static_cast<std::size_t>(free_index[static_cast<std::size_t>(k)])].from_unit(unit[k]);
    }
    return theta;
  };
  const UnitLogLikelihood unit_log_likelihood = [&](const Vector& unit, std::int64_t& calls) {
    if (!inside_unit_cube(unit)) return -kInfinity;
    ++calls;
    double value;
    try {
      value = log_likelihood(to_theta(unit));
    } catch (const core::NumericalError&) {
      return -kInfinity;
    }
    if (std::isnan(value)) return -kInfinity;
    if (value == kInfinity) {
      throw core::NumericalError("log-likelihood returned +inf; a likelihood must be bounded");
    }
    return value;
  };

  const Fingerprint fingerprint = fingerprint_of(priors, settings, d, method, slices);
  RunState state;
  bool resumed = false;
  if (!settings.checkpoint_path.empty() && std::filesystem::exists(settings.checkpoint_path)) {
    try {
      state = read_checkpoint(settings.checkpoint_path, fingerprint);
      resumed = true;
    } catch (const StaleCheckpoint& stale) {
      if (!settings.replace_stale_checkpoint) throw;
      const std::string aside = settings.checkpoint_path + ".stale";
      std::filesystem::rename(settings.checkpoint_path, aside);
      std::cerr << settings.label << ": " << settings.checkpoint_path
                << " was written for another configuration; moved to " << aside << ", starting afresh" << std::endl;
    }
  }
  if (resumed) {
    if (!settings.quiet) {
      std::cerr << settings.label << ": resuming from " << settings.checkpoint_path << " at iteration "
                << state.iterations << " (" << state.calls << " calls)" << std::endl;
    }
  } else {
    state.insertion = InsertionIndexTest(K);
    // Initial live points: uniform in the cube, all kept (-inf ones are a plateau of L = 0
    // that the plateau rule kills first, so the prior volume stays right).
    Random random(settings.seed, StreamPurpose::kInitialLivePoints, 0);
    const auto prior_draw = [&]() {
      Vector unit(d);
      for (int i = 0; i < d; ++i) unit[i] = random.uniform();
      return unit;
    };
    bool any_finite = false;
    for (int k = 0; k < K; ++k) {
      state.live_unit.push_back(prior_draw());
      state.live_log_likelihood.push_back(-kInfinity);
    }
    if (settings.clustering) {
      // One cluster, the whole cube, until the first bound.
      state.live_cluster.assign(static_cast<std::size_t>(K), 0);
      state.cluster_log_volume = {0.0};
      state.cluster_bound.assign(1, {});
      state.cluster_uniform_bound.assign(1, {});
    }
    for (int k = 0; k < K; ++k) {
      state.live_log_likelihood[static_cast<std::size_t>(k)] =
          unit_log_likelihood(state.live_unit[static_cast<std::size_t>(k)], state.calls);
      any_finite = any_finite || std::isfinite(state.live_log_likelihood[static_cast<std::size_t>(k)]);
    }
    // None inside the likelihood's support (a constraint such as the refine's positions
    // threshold leaving a small part of the prior): more prior draws, up to
    // initial_draws_per_live_point per live point, until the K slots hold K finite points. Of D
    // draws n were finite, so the support's prior fraction is ~n / D; the plateau rule then
    // leaves X0 (n + 1) / (K + 1) after the K - n slots still at -inf, hence
    // X0 = (n / D) (K + 1) / (n + 1) (= n / D when n = K, with a relative error ~1 / sqrt(n)).
    if (!any_finite) {
      std::int64_t draws = K, found = 0;
      const std::int64_t max_draws = static_cast<std::int64_t>(K) * settings.initial_draws_per_live_point;
      while (found < K && draws < max_draws) {
        const Vector unit = prior_draw();
        ++draws;
        const double value = unit_log_likelihood(unit, state.calls);
        if (std::isfinite(value)) {
          state.live_unit[static_cast<std::size_t>(found)] = unit;
          state.live_log_likelihood[static_cast<std::size_t>(found)] = value;
          ++found;
        }
      }
      if (found == 0) {
        throw core::NumericalError(settings.label + ": every initial live point has ln L = -inf; got " +
                                   std::to_string(draws) + " rejected prior draws; expected some inside the "
                                   "likelihood's support");
      }
      const double n = static_cast<double>(found);
      state.integral.log_volume = std::log(n / static_cast<double>(draws)) + std::log((K + 1.0) / (n + 1.0));
      state.initial_log_volume_variance = 1.0 / n;
      if (settings.clustering) state.cluster_log_volume = {state.integral.log_volume};
      if (!settings.quiet) {
        std::cerr << settings.label << ": no initial live point had a finite ln L; " << draws << " prior draws found "
                  << found << std::endl;
      }
    }
  }
  Integrator integrator;
  integrator.restore(state.integral);
  Bound bound(state.bound);
  Bound uniform_bound(state.uniform_bound);
  const bool clustering = settings.clustering;
  std::vector<Bound> cluster_bounds, cluster_uniform_bounds;
  for (std::size_t c = 0; c < state.cluster_bound.size(); ++c) {
    cluster_bounds.emplace_back(state.cluster_bound[c]);
    cluster_uniform_bounds.emplace_back(state.cluster_uniform_bound[c]);
  }
  // ln of the sum of the clusters' volumes (exactly the one value when there is one).
  auto total_log_volume = [&]() {
    double largest = -kInfinity;
    for (double v : state.cluster_log_volume) largest = std::max(largest, v);
    if (largest == -kInfinity) return -kInfinity;
    double sum = 0.0;
    for (double v : state.cluster_log_volume) sum += std::exp(v - largest);
    return largest + std::log(sum);
  };
  auto cluster_size = [&](int cluster) {
    return static_cast<int>(std::count(state.live_cluster.begin(), state.live_cluster.end(), cluster));
  };

  const double log_shrink = std::log((K + 1.0) / K);
  auto worst_index = [&]() {
    std::size_t worst = 0;
    for (std::size_t k = 1; k < state.live_log_likelihood.size(); ++k) {
      if (state.live_log_likelihood[k] < state.live_log_likelihood[worst]) worst = k;
    }
    return worst;
  };
  auto remaining_dlogz = [&]() {
    const double best = *std::max_element(state.live_log_likelihood.begin(), state.live_log_likelihood.end());
    if (integrator.log_z() == -kInfinity) return kInfinity;
    return log_add_exp(0.0, best + integrator.log_volume() - integrator.log_z());
  };
  // Kills the worst live point and returns its slot.
  auto kill_worst = [&]() {
    const std::size_t worst = worst_index();
    const double worst_value = state.live_log_likelihood[worst];
    if (state.plateau_left == 0) {
      std::int64_t tied = 0;
      for (double v : state.live_log_likelihood) tied += v == worst_value ? 1 : 0;
      if (tied > 1) {
        // Plateau (notes §3.1): the n tied points are a uniform draw of n of the K live
        // points, so each takes X / (K + 1), leaving X (1 - n / (K + 1)) after the last.
        state.plateau_left = tied;
        state.plateau_log_dvol = integrator.log_volume() - std::log(K + 1.0);
      }
    }
    double log_volume;
    if (state.plateau_left > 0) {
      log_volume = integrator.log_volume() +
                   std::log1p(-std::exp(state.plateau_log_dvol - integrator.log_volume()));
      --state.plateau_left;
      if (clustering && state.cluster_log_volume.size() == 1) {
        state.cluster_log_volume[0] = log_volume;
      } else if (clustering) {
        for (double& v : state.cluster_log_volume) v += log_volume - integrator.log_volume();
      }
    } else if (clustering) {
      // The worst point is its cluster's worst too: that cluster's X shrinks by n_c/(n_c+1)
      // (Handley et al. 2015b); the last point of a cluster takes what is left of it.
      const int cluster = state.live_cluster[worst];
      const int size = cluster_size(cluster);
      double& cluster_volume = state.cluster_log_volume[static_cast<std::size_t>(cluster)];
      cluster_volume = size > 1 ? cluster_volume - std::log((size + 1.0) / size) : -kInfinity;
      log_volume = total_log_volume();
    } else {
      log_volume = integrator.log_volume() - log_shrink;
    }
    const double log_weight = integrator.add(worst_value, log_volume);
    state.dead.push_back({state.live_unit[worst], worst_value, log_volume, log_weight, static_cast<int>(worst)});
    ++state.iterations;
    return worst;
  };
  // Clustering: new clusters, their volumes handed over from the old ones, their bounds.
  auto rebuild_clusters = [&](const Matrix& points) {
    Random cluster_random(settings.seed, StreamPurpose::kCluster, state.bounds_built);
    const std::vector<int> labels = find_clusters(points, settings.cluster, cluster_random, state.live_cluster);
    const int clusters = 1 + *std::max_element(labels.begin(), labels.end());
    const int old_clusters = static_cast<int>(state.cluster_log_volume.size());
    // Old cluster o with n_o points, m_oj of them now in cluster j: X_j = sum_o X_o m_oj / n_o.
    // When the partition is the old one relabelled, the volumes are copied exactly.
    std::vector<int> image(static_cast<std::size_t>(old_clusters), -1);
    bool same = clusters == old_clusters;
    for (int k = 0; k < K && same; ++k) {
      int& target = image[static_cast<std::size_t>(state.live_cluster[static_cast<std::size_t>(k)])];
      if (target == -1) target = labels[static_cast<std::size_t>(k)];
      same = target == labels[static_cast<std::size_t>(k)];
    }
    std::vector<double> volume(static_cast<std::size_t>(clusters), -kInfinity);
    if (same) {
      for (int o = 0; o < old_clusters; ++o) {
        if (image[static_cast<std::size_t>(o)] >= 0) {
          volume[static_cast<std::size_t>(image[static_cast<std::size_t>(o)])] = state.cluster_log_volume[static_cast<std::size_t>(o)];
        }
      }
    } else {
      std::vector<int> size(static_cast<std::size_t>(old_clusters), 0);
      for (int c : state.live_cluster) ++size[static_cast<std::size_t>(c)];
      for (int k = 0; k < K; ++k) {
        const auto o = static_cast<std::size_t>(state.live_cluster[static_cast<std::size_t>(k)]);
        double& v = volume[static_cast<std::size_t>(labels[static_cast<std::size_t>(k)])];
        v = log_add_exp(v, state.cluster_log_volume[o] - std::log(static_cast<double>(size[o])));
      }
    }
    state.live_cluster = labels;
    state.cluster_log_volume = volume;
    state.max_clusters = std::max<std::int64_t>(state.max_clusters, clusters);
    cluster_bounds.assign(static_cast<std::size_t>(clusters), Bound());
    cluster_uniform_bounds.assign(static_cast<std::size_t>(clusters), Bound());
    Random random(settings.seed, StreamPurpose::kBound, state.bounds_built);
    double log_uniform_volume = -kInfinity;
    // A cluster of at most d points has no full-rank covariance: its bound is the clusters'
    // pooled within-cluster covariance scaled to hold it (sampler/cluster.hpp).
    const Matrix pooled = clusters > 1 ? pooled_within_covariance(points, labels) : Matrix();
    for (int c = 0; c < clusters; ++c) {
      std::vector<int> members;
      for (int k = 0; k < K; ++k) {
        if (labels[static_cast<std::size_t>(k)] == c) members.push_back(k);
      }
      Matrix own(d, static_cast<Eigen::Index>(members.size()));
      for (std::size_t m = 0; m < members.size(); ++m) {
        own.col(static_cast<Eigen::Index>(m)) = points.col(members[m]);
      }
      const bool small = clusters > 1 && static_cast<int>(members.size()) <= d;
      const Bound built = small ? Bound({pooled_ellipsoid(own, pooled)}) : bound_live_points(own, settings.bound);
      if (method == Method::kUniform || (method == Method::kAuto && d <= settings.hybrid_uniform_max_dim)) {
        const double expansion = small ? 1.0 : bootstrap_expansion(own, settings.bound, settings.bootstraps, random);
        cluster_uniform_bounds[static_cast<std::size_t>(c)] = built.scaled(expansion);
        log_uniform_volume = log_add_exp(log_uniform_volume, cluster_uniform_bounds[static_cast<std::size_t>(c)].log_volume_sum());
      }
      if (method != Method::kUniform) {
        cluster_bounds[static_cast<std::size_t>(c)] = built.scaled(std::pow(settings.slice_enlarge, 1.0 / d));
      }
    }
    ++state.bounds_built;
    const double log_uniform_calls = log_uniform_volume - integrator.log_volume();
    state.use_uniform =
        method == Method::kUniform ||
        (method == Method::kAuto && d <= settings.hybrid_uniform_max_dim &&
         log_uniform_calls < std::log(settings.hybrid_uniform_calls_per_slice * slice_settings.slices));
    state.cluster_bound.clear();
    state.cluster_uniform_bound.clear();
    for (int c = 0; c < clusters; ++c) {
      state.cluster_bound.push_back(cluster_bounds[static_cast<std::size_t>(c)].ellipsoids());
      state.cluster_uniform_bound.push_back(cluster_uniform_bounds[static_cast<std::size_t>(c)].ellipsoids());
    }
    state.iteration_of_bound = state.iterations;
    state.bounded = true;
  };
  auto rebuild_bound = [&]() {
    Matrix points(d, K);
    for (int k = 0; k < K; ++k) points.col(k) = state.live_unit[static_cast<std::size_t>(k)];
    if (clustering) {
      rebuild_clusters(points);
      return;
    }
    Bound built = bound_live_points(points, settings.bound);
    if (method == Method::kUniform ||
        (method == Method::kAuto && d <= settings.hybrid_uniform_max_dim)) {
      Random random(settings.seed, StreamPurpose::kBound, state.bounds_built);
      const double expansion = bootstrap_expansion(points, settings.bound, settings.bootstraps, random);
      uniform_bound = built.scaled(expansion);
    } else {
      uniform_bound = Bound();
    }
    if (method != Method::kUniform) {
      bound = built.scaled(std::pow(settings.slice_enlarge, 1.0 / d));
    } else {
      bound = Bound();
    }
    ++state.bounds_built;
    // Hybrid: expected calls per uniform point V_bound / X (the sum of ellipsoid volumes,
    // counting overlaps and the parts outside the cube, so it errs toward slicing).
    const double log_uniform_calls = uniform_bound.empty() ? kInfinity
                                         : uniform_bound.log_volume_sum() - integrator.log_volume();
    state.use_uniform =
        method == Method::kUniform ||
        (method == Method::kAuto && d <= settings.hybrid_uniform_max_dim &&
         log_uniform_calls < std::log(settings.hybrid_uniform_calls_per_slice * slice_settings.slices));
    state.bound = bound.ellipsoids();
    state.uniform_bound = uniform_bound.ellipsoids();
    state.iteration_of_bound = state.iterations;
    state.bounded = true;
  };

  auto last_checkpoint = Clock::now();
  auto last_progress = Clock::now();
  const std::int64_t session_iterations_start = state.iterations;
  std::int64_t iteration_of_checkpoint = state.iterations;
  auto wall_now = [&]() {
    return state.wall_before + std::chrono::duration<double>(Clock::now() - session_start).count();
  };
  // The caller's totals to store: those this session resumed with plus its own since.
  auto counters_now = [&]() {
    std::vector<std::int64_t> totals = state.counters_before;
    if (settings.counters) {
      const std::vector<std::int64_t> session = settings.counters();
      if (totals.size() < session.size()) totals.resize(session.size(), 0);
      for (std::size_t k = 0; k < session.size(); ++k) totals[k] += session[k];
    }
    return totals;
  };
  std::string termination;
  std::int64_t failed_in_a_row = 0;  // chains since the last new live point that found none
  std::int64_t calls_at_new_point = state.calls;
  const std::int64_t initial_calls = resumed ? 0 : state.calls;
  (void)initial_calls;

  for (;;) {
    // ---- stopping rules, checked before every kill
    auto should_stop = [&]() -> bool {
      const auto [low, high] = std::minmax_element(state.live_log_likelihood.begin(),
                                                    state.live_log_likelihood.end());
      if (remaining_dlogz() < settings.dlogz) termination = "dlogz";
      else if (*low == *high && state.plateau_left == 0) termination = "plateau";
      else if (settings.max_iterations > 0 && state.iterations >= settings.max_iterations)
        termination = "max_iterations";
      else if (settings.max_calls > 0 && state.calls >= settings.max_calls) termination = "max_calls";
      return !termination.empty();
    };
    if (should_stop()) break;

    // ---- the bound
    if (!state.bounded) {
      const double efficiency =
          static_cast<double>(state.iterations) / std::max<std::int64_t>(1, state.calls - K);
      if (state.calls >= settings.first_bound_calls_ratio * K &&
          efficiency < settings.first_bound_efficiency) {
        rebuild_bound();
      }
    } else if (state.iterations - state.iteration_of_bound >= bound_interval) {
      rebuild_bound();
    }

    // ---- one batch of independent chains at the current threshold
    const double threshold = state.live_log_likelihood[worst_index()];
    const int chains = settings.threads;
    std::vector<ChainResult> results(static_cast<std::size_t>(chains));
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(chains));
    std::vector<int> chain_cluster(static_cast<std::size_t>(chains), 0);
    const std::uint64_t first_chain = state.chains_started;
    state.chains_started += static_cast<std::uint64_t>(chains);
    auto run_chain = [&](int c) {
      try {
        Random random(settings.seed, StreamPurpose::kChain, first_chain + static_cast<std::uint64_t>(c));
        // Clustering: the new point's cluster, drawn with probability proportional to its X
        // among the clusters with a live point above the threshold (no draw when one has).
        int cluster = 0;
        if (clustering && state.bounded) {
          std::vector<int> candidates;
          for (std::size_t k = 0; k < static_cast<std::size_t>(K); ++k) {
            const int owner = state.live_cluster[k];
            if (state.live_log_likelihood[k] > threshold &&
                std::find(candidates.begin(), candidates.end(), owner) == candidates.end()) {
              candidates.push_back(owner);
            }
          }
          std::sort(candidates.begin(), candidates.end());
          cluster = candidates.front();
          if (candidates.size() > 1) {
            double largest = -kInfinity;
            for (int k : candidates) largest = std::max(largest, state.cluster_log_volume[static_cast<std::size_t>(k)]);
            std::vector<double> cumulative;
            double total = 0.0;
            for (int k : candidates) {
              total += std::exp(state.cluster_log_volume[static_cast<std::size_t>(k)] - largest);
              cumulative.push_back(total);
            }
            const double pick = random.uniform() * total;
            std::size_t index = 0;
            while (index + 1 < cumulative.size() && cumulative[index] <= pick) ++index;
            cluster = candidates[index];
          }
        }
        chain_cluster[static_cast<std::size_t>(c)] = cluster;
        const Bound& chain_bound = clustering ? cluster_bounds[static_cast<std::size_t>(cluster)] : bound;
        const Bound& chain_uniform_bound =
            clustering ? cluster_uniform_bounds[static_cast<std::size_t>(cluster)] : uniform_bound;
        if (!state.bounded) {
          results[static_cast<std::size_t>(c)] =
              propose_cube(d, threshold, unit_log_likelihood, random, max_draws_per_proposal);
        } else if (state.use_uniform) {
          results[static_cast<std::size_t>(c)] = propose_uniform(
              chain_uniform_bound, threshold, unit_log_likelihood, random, max_draws_per_proposal);
        } else {
          // Start from a live point strictly above the threshold.
          std::size_t start;
          do start = random.below(static_cast<std::uint64_t>(K));
          while (!(state.live_log_likelihood[start] > threshold) ||
                 (clustering && state.live_cluster[start] != cluster));
          if (method == Method::kWalk) {
            WalkSettings walk = walk_settings;
            walk.scale = state.walk_scale;
            results[static_cast<std::size_t>(c)] =
                propose_walk(chain_bound, state.live_unit[start], state.live_log_likelihood[start], threshold,
                             unit_log_likelihood, random, walk);
          } else {
            results[static_cast<std::size_t>(c)] =
                propose_slice(chain_bound, state.live_unit[start], state.live_log_likelihood[start],
                              threshold, unit_log_likelihood, random, slice_settings);
          }
        }
      } catch (...) {
        errors[static_cast<std::size_t>(c)] = std::current_exception();
      }
    };
    if (chains == 1) {
      run_chain(0);
    } else {
      std::vector<std::thread> workers;
      for (int c = 1; c < chains; ++c) workers.emplace_back(run_chain, c);
      run_chain(0);
      for (auto& worker : workers) worker.join();
    }
    for (const auto& error : errors) {
      if (error) std::rethrow_exception(error);
    }

    // ---- take the results in chain order
    bool stopped = false;
    std::int64_t walk_accepted = 0, walk_rejected = 0;
    for (const auto& result : results) {
      walk_accepted += result.accepted;
      walk_rejected += result.rejected;
    }
    if (method == Method::kWalk) {
      state.walk_scale = adapt_walk_scale(state.walk_scale, walk_accepted, walk_rejected,
                                          settings.walk_acceptance, d);
    }
    for (std::size_t c = 0; c < results.size(); ++c) {
      auto& result = results[c];
      state.calls += result.calls;
      if (!result.moved) {
        ++state.failed_chains;
        ++failed_in_a_row;
        continue;
      }
      if (stopped) continue;
      if (should_stop()) {
        stopped = true;
        continue;
      }
      const double current = state.live_log_likelihood[worst_index()];
      if (!(result.log_likelihood > current)) {
        ++state.stale_proposals;
        continue;
      }
      if (state.bounded && state.use_uniform) ++state.uniform_points;
      failed_in_a_row = 0;
      calls_at_new_point = state.calls;
      const std::size_t slot = kill_worst();
      state.live_unit[slot] = result.unit;
      state.live_log_likelihood[slot] = result.log_likelihood;
      // While L = 0 points remain (threshold -inf), the live set is not one constrained-prior
      // sample, so those insertions say nothing about the proposals.
      if (std::isfinite(current)) state.insertion.add(result.log_likelihood, state.live_log_likelihood, slot);
      if (clustering) state.live_cluster[slot] = chain_cluster[c];
    }
    if (stopped) break;
    if (settings.max_calls_per_new_point > 0 && state.calls - calls_at_new_point >= settings.max_calls_per_new_point) {
      termination = "stalled";
      std::cerr << settings.label << ": warning: stalled at iteration " << state.iterations << ": "
                << state.calls - calls_at_new_point << " calls since the last new live point ("
                << failed_in_a_row << " chains in a row found no point above ln L = "
                << state.live_log_likelihood[worst_index()]
                << ": the constrained region is thinner than the chains resolve); the run ends "
                   "here, its evidence and posterior from what it has\n";
      break;
    }

    // ---- checkpoint and progress between batches
    const auto now = Clock::now();
    if (!settings.checkpoint_path.empty()) {
      const bool by_time = std::chrono::duration<double>(now - last_checkpoint).count() >=
                           settings.checkpoint_seconds;
      const bool by_iterations = settings.checkpoint_iterations > 0 &&
                                 state.iterations - iteration_of_checkpoint >= settings.checkpoint_iterations;
      if (by_time || by_iterations) {
        state.integral = integrator.state();
        write_checkpoint(settings.checkpoint_path, fingerprint, state, wall_now(), counters_now());
        last_checkpoint = now;
        iteration_of_checkpoint = state.iterations;
      }
    }
    if (!settings.quiet &&
        std::chrono::duration<double>(now - last_progress).count() >= settings.progress_seconds) {
      last_progress = now;
      const double session_seconds = std::chrono::duration<double>(now - session_start).count();
      const double per_iteration =
          session_seconds / std::max<std::int64_t>(1, state.iterations - session_iterations_start);
      // Iterations until L_max X / Z falls to dlogz, at the current L_max (a lower bound).
      const double best = *std::max_element(state.live_log_likelihood.begin(), state.live_log_likelihood.end());
      const double target = std::log(settings.dlogz) + integrator.log_z() - best;
      const double iterations_left = std::max(0.0, (integrator.log_volume() - target) * K);
      std::ostringstream line;
      line << settings.label << ": it " << state.iterations << "  ln Z " << integrator.log_z()
           << "  dlogz " << remaining_dlogz() << " > " << settings.dlogz << "  calls " << state.calls
           << " (" << static_cast<long long>(state.calls / std::max(1e-9, wall_now())) << "/s)"
           << "  eta >= " << format_duration(iterations_left * per_iteration);
      std::cerr << line.str() << std::endl;
    }
  }

  // ---- add the final live points (ln X_j = ln X + ln(1 - j/(K+1)), ascending ln L)
  std::vector<std::size_t> order(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) order[static_cast<std::size_t>(k)] = static_cast<std::size_t>(k);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return state.live_log_likelihood[a] < state.live_log_likelihood[b];
  });
  const double log_volume_final = integrator.log_volume();
  std::vector<DeadPoint> samples = state.dead;
  // Clustering: cluster c's n_c live points share its X_c as a run's last live points share
  // X: after the j-th of them X_c (1 - j / (n_c + 1)) is left.
  const std::vector<double> cluster_final = state.cluster_log_volume;
  std::vector<int> cluster_taken(cluster_final.size(), 0);
  for (int j = 1; j <= K; ++j) {
    const std::size_t k = order[static_cast<std::size_t>(j - 1)];
    double log_volume = log_volume_final + std::log1p(-static_cast<double>(j) / (K + 1.0));
    if (clustering && cluster_final.size() > 1) {
      const auto c = static_cast<std::size_t>(state.live_cluster[k]);
      ++cluster_taken[c];
      for (std::size_t o = 0; o < cluster_final.size(); ++o) {
        const double size = cluster_size(static_cast<int>(o));
        state.cluster_log_volume[o] = cluster_final[o] + std::log1p(-cluster_taken[o] / (size + 1.0));
      }
      log_volume = total_log_volume();
    }
    const double log_weight = integrator.add(state.live_log_likelihood[k], log_volume);
    samples.push_back({state.live_unit[k], state.live_log_likelihood[k], log_volume, log_weight,
                       static_cast<int>(k)});
  }

  // ---- the result
  Result result;
  result.priors = priors;
  result.free_dim = d;
  result.log_z = integrator.log_z();
  result.information = integrator.information();
  result.log_z_err_information = std::sqrt(integrator.log_z_variance() + state.initial_log_volume_variance);
  result.calls = state.calls;
  result.iterations = state.iterations;
  result.failed_chains = state.failed_chains;
  result.stale_proposals = state.stale_proposals;
  result.termination = termination;
  result.live_points = K;
  result.threads = settings.threads;
  result.method = method == Method::kAuto ? "hybrid" : method_name(method);
  result.uniform_points = state.uniform_points;
  if (clustering) {
    result.clusters = 0;
    for (std::size_t c = 0; c < cluster_final.size(); ++c) result.clusters += cluster_size(static_cast<int>(c)) > 0 ? 1 : 0;
    result.max_clusters = static_cast<int>(state.max_clusters);
  }
  result.slices = slices;
  result.insertion = state.insertion;
  result.insertion_partial = state.insertion_partial;
  if (resumed) {
    result.counters_before_resume = state.counters_before;
    result.counters_partial = state.counters_partial;
  }
  result.seed = settings.seed;
  result.dlogz = settings.dlogz;
  double sum_w = 0.0, sum_w2 = 0.0;
  result.max_log_likelihood = -kInfinity;
  std::size_t best = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& p = samples[i];
    result.samples.push_back(to_theta(p.unit));
    result.log_likelihood.push_back(p.log_likelihood);
    result.log_volume.push_back(p.log_volume);
    const double lw = p.log_weight - result.log_z;
    result.log_weight.push_back(lw);
    result.slot.push_back(p.slot);
    sum_w += std::exp(lw);
    sum_w2 += std::exp(2 * lw);
    if (p.log_likelihood > result.max_log_likelihood) {
      result.max_log_likelihood = p.log_likelihood;
      best = i;
    }
  }
  result.max_likelihood = result.samples[best];
  result.effective_sample_size = sum_w * sum_w / std::max(sum_w2, 1e-300);
  {
    Random random(settings.seed, StreamPurpose::kResampleError, 0);
    const std::vector<double> realisations = resampled_log_z(
        result.log_likelihood, result.slot, K, settings.error_realisations, random);
    double mean = 0.0;
    for (double v : realisations) mean += v;
    mean /= static_cast<double>(realisations.size());
    double variance = 0.0;
    for (double v : realisations) variance += (v - mean) * (v - mean);
    variance /= std::max<double>(1.0, static_cast<double>(realisations.size()) - 1.0);
    result.log_z_err = std::sqrt(variance + state.initial_log_volume_variance);
  }
  {
    // Systematic resampling to equal weights (as many draws as samples).
    Random random(settings.seed, StreamPurpose::kEqualWeight, 0);
    const std::size_t n = samples.size();
    const double offset = random.uniform();
    double cumulative = 0.0;
    std::size_t i = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double position = (static_cast<double>(j) + offset) / static_cast<double>(n);
      while (i + 1 < n && cumulative + std::exp(result.log_weight[i]) < position * sum_w) {
        cumulative += std::exp(result.log_weight[i]);
        ++i;
      }
      result.equal_weight.push_back(i);
    }
  }
  if (settings.ensemble.steps > 0 && d > 0) {
    // Walkers start at equal-weight samples spread evenly over the resampled list (which
    // runs in ln L order), so they span the posterior's likelihood levels.
    const int walkers = ensemble_walkers(d, settings.ensemble);
    std::vector<Vector> starts;
    std::vector<double> start_values;
    const std::size_t n = result.equal_weight.size();
    for (int w = 0; w < walkers; ++w) {
      const std::size_t i = result.equal_weight[std::min(
          n - 1, static_cast<std::size_t>((w + 0.5) * static_cast<double>(n) / walkers))];
      starts.push_back(samples[i].unit);
      start_values.push_back(samples[i].log_likelihood);
    }
    const EnsembleRun run = run_stretch_ensemble(unit_log_likelihood, starts, start_values, settings.ensemble,
                                                 settings.seed, settings.threads);
    for (std::size_t i = 0; i < run.unit.size(); ++i) {
      result.ensemble_samples.push_back(to_theta(run.unit[i]));
      result.ensemble_log_likelihood.push_back(run.log_likelihood[i]);
      if (run.log_likelihood[i] > result.max_log_likelihood) {
        result.max_log_likelihood = run.log_likelihood[i];
        result.max_likelihood = result.ensemble_samples.back();
      }
    }
    result.ensemble_calls = run.calls;
    result.ensemble_acceptance = run.acceptance;
    result.ensemble_walkers = run.walkers;
    result.ensemble_steps = settings.ensemble.steps;
    result.calls += run.calls;
    if (!settings.quiet) {
      std::cerr << settings.label << ": ensemble " << run.walkers << " walkers x " << settings.ensemble.steps
                << " steps, acceptance " << run.acceptance << ", calls " << run.calls << std::endl;
    }
  }
  result.wall_seconds = wall_now();
  if (!settings.checkpoint_path.empty() && !settings.keep_checkpoint) {
    std::error_code ignored;
    std::filesystem::remove(settings.checkpoint_path, ignored);
  }
  if (!settings.quiet) {
    std::cerr << settings.label << ": done (" << termination << ") it " << result.iterations
              << "  ln Z " << result.log_z << " +- " << result.log_z_err << "  calls " << result.calls
              << "  " << format_duration(result.wall_seconds) << std::endl;
  }
  return result;
}

}  // namespace sublens::sampler
