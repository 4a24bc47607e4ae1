#include "sampler/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "core/error.hpp"
#include "sampler/random.hpp"

namespace sublens::sampler {

int ensemble_walkers(int free_dim, const EnsembleSettings& settings) {
  const int walkers = std::max(4, settings.walkers_per_dimension * free_dim);
  return walkers + walkers % 2;
}

EnsembleRun run_stretch_ensemble(const UnitLogLikelihood& log_likelihood,
                                 const std::vector<Vector>& starts,
                                 const std::vector<double>& start_log_likelihood,
                                 const EnsembleSettings& settings, std::uint64_t seed, int threads) {
  const int walkers = static_cast<int>(starts.size());
  if (walkers < 4 || walkers % 2 != 0 || start_log_likelihood.size() != starts.size())
    throw core::InternalError("run_stretch_ensemble: " + std::to_string(walkers) +
                              " walkers (with " + std::to_string(start_log_likelihood.size()) +
                              " ln L); expected an even number of at least 4");
  if (!(settings.stretch > 1.0))
    throw core::InternalError("run_stretch_ensemble: stretch must exceed 1");
  const int dim = static_cast<int>(starts.front().size());
  std::vector<Vector> position = starts;
  std::vector<double> value = start_log_likelihood;
  const int burn_in = static_cast<int>(std::floor(settings.burn_in_fraction * settings.steps));
  const int half = walkers / 2;
  const double a = settings.stretch;

  EnsembleRun run;
  run.walkers = walkers;
  std::vector<std::int64_t> calls(static_cast<std::size_t>(walkers), 0);
  std::vector<char> accepted(static_cast<std::size_t>(walkers), 0);
  std::int64_t accepted_total = 0, proposed_total = 0;
  const int workers = std::max(1, std::min(threads, half));

  for (int step = 0; step < settings.steps; ++step) {
    for (int group = 0; group < 2; ++group) {
      // Walkers group*half .. group*half + half - 1 move; partners come from the other half.
      const int first = group * half, partner_first = (1 - group) * half;
      auto move = [&](int k) {
        Random random(seed, StreamPurpose::kEnsemble,
                      static_cast<std::uint64_t>(step) * static_cast<std::uint64_t>(walkers) +
                          static_cast<std::uint64_t>(k));
        const int j = partner_first + static_cast<int>(random.below(static_cast<std::uint64_t>(half)));
        const double u = random.uniform();
        const double z = std::pow((a - 1.0) * u + 1.0, 2) / a;  // g(z) ~ 1/sqrt(z) on [1/a, a]
        const Vector proposal = position[static_cast<std::size_t>(j)] +
                                z * (position[static_cast<std::size_t>(k)] - position[static_cast<std::size_t>(j)]);
        const double proposal_value = log_likelihood(proposal, calls[static_cast<std::size_t>(k)]);
        const double log_ratio = (dim - 1) * std::log(z) + proposal_value - value[static_cast<std::size_t>(k)];
        const bool accept = std::isfinite(proposal_value) && std::log(random.uniform_open()) < log_ratio;
        accepted[static_cast<std::size_t>(k)] = accept;
        if (accept) {
          position[static_cast<std::size_t>(k)] = proposal;
          value[static_cast<std::size_t>(k)] = proposal_value;
        }
      };
      if (workers == 1) {
        for (int k = first; k < first + half; ++k) move(k);
      } else {
        std::vector<std::thread> pool;
        for (int w = 0; w < workers; ++w)
          pool.emplace_back([&, w] {
            for (int k = first + w; k < first + half; k += workers) move(k);
          });
        for (auto& t : pool) t.join();
      }
      for (int k = first; k < first + half; ++k) accepted_total += accepted[static_cast<std::size_t>(k)];
      proposed_total += half;
    }
    if (step >= burn_in) {
      for (int k = 0; k < walkers; ++k) {
        run.unit.push_back(position[static_cast<std::size_t>(k)]);
        run.log_likelihood.push_back(value[static_cast<std::size_t>(k)]);
      }
    }
  }
  for (std::int64_t c : calls) run.calls += c;
  run.acceptance = proposed_total > 0 ? static_cast<double>(accepted_total) / static_cast<double>(proposed_total) : 0.0;
  return run;
}

}  // namespace sublens::sampler
