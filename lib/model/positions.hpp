// The positions threshold of the paper's software (PyAutoLens SettingsLens(positions_threshold)
// with the mass pipeline's image_plane_multiple_image_positions, notes/pyautolens.md §7): the
// multiple images of one source-plane point under an earlier, trusted fit must trace, through
// every lens model the search tries, to source-plane points no farther apart than a threshold;
// a model that fails is rejected (ln L = -inf) before its image is computed. It keeps a
// pixelised source from the demagnified solutions of Maresca et al. 2021 (paper §3.2), where
// the reconstruction is a copy of the lensed arcs through a lens too weak to form them.
#pragma once

#include <atomic>
#include <memory>
#include <vector>

#include "io/json.hpp"
#include "model/linear_mass_cache.hpp"
#include "profiles/registry.hpp"

namespace sublens::model {

struct PositionsThreshold {
  std::vector<double> x, y;  // image-plane positions [arcsec]
  double threshold = 0;      // the largest source-plane separation allowed [arcsec]
  bool enabled() const { return !x.empty(); }
  // {"x": [..], "y": [..], "threshold": t}: two or more finite positions of equal count and a
  // positive threshold (DataError naming the node's field otherwise).
  static PositionsThreshold from_json(const io::JsonNode& node);
  io::Json to_json() const;
};

// The check itself. Thread-safe (the sampler's chains call it concurrently); the decomposed
// model's stars are traced through a LinearMassCache at the positions.
class PositionsCheck {
 public:
  explicit PositionsCheck(PositionsThreshold positions);
  const PositionsThreshold& positions() const { return positions_; }
  // The largest pairwise separation of the positions traced through `mass` [arcsec].
  double max_separation(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass) const;
  // max_separation <= threshold; a failure is counted.
  bool passes(const profiles::ProfileContext& context, const std::vector<profiles::ProfileSpec>& mass) const;
  long rejections() const { return rejections_.load(); }

 private:
  PositionsThreshold positions_;
  double radius_max_ = 0;  // the farthest position from the origin (the deflection window)
  std::unique_ptr<LinearMassCache> cache_;
  mutable std::atomic<long> rejections_{0};
};

}  // namespace sublens::model
