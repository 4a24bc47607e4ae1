#include "model/positions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sublens::model {

PositionsThreshold PositionsThreshold::from_json(const io::JsonNode& node) {
  node.reject_unknown_keys({"x", "y", "threshold"});
  PositionsThreshold positions;
  positions.x = node.at("x").numbers();
  positions.y = node.at("y").numbers();
  positions.threshold = node.at("threshold").number();
  if (positions.x.size() != positions.y.size() || positions.x.size() < 2) {
    const char* shorter = positions.y.size() < positions.x.size() ? "y" : "x";
    throw core::DataError(node.at(shorter).where(), "the positions need two or more (x, y) pairs",
                          std::to_string(positions.x.size()) + " x and " + std::to_string(positions.y.size()) + " y",
                          "equal counts of at least 2");
  }
  if (!(positions.threshold > 0)) {
    throw core::DataError(node.at("threshold").where(), "the positions threshold must be positive",
                          core::to_string_exact(positions.threshold), "> 0 arcsec");
  }
  return positions;
}

io::Json PositionsThreshold::to_json() const { return {{"x", x}, {"y", y}, {"threshold", threshold}}; }

PositionsCheck::PositionsCheck(PositionsThreshold positions) : positions_(std::move(positions)) {
  for (std::size_t k = 0; k < positions_.x.size(); ++k) {
    radius_max_ = std::max(radius_max_, std::hypot(positions_.x[k], positions_.y[k]));
  }
  cache_ = std::make_unique<LinearMassCache>(positions_.x.data(), positions_.y.data(), positions_.x.size());
}

double PositionsCheck::max_separation(const profiles::ProfileContext& model_context,
                                      const std::vector<profiles::ProfileSpec>& mass) const {
  profiles::ProfileContext context = model_context;
  if (context.deflection_window > 0) context.deflection_window = std::max(context.deflection_window, radius_max_);
  const std::size_t n = positions_.x.size();
  thread_local std::vector<double> alpha_x, alpha_y;
  alpha_x.assign(n, 0.0);
  alpha_y.assign(n, 0.0);
  cache_->add_deflections(context, mass, alpha_x.data(), alpha_y.data());
  for (std::size_t i = 0; i < n; ++i) {
    alpha_x[i] = positions_.x[i] - alpha_x[i];  // now beta
    alpha_y[i] = positions_.y[i] - alpha_y[i];
    if (!std::isfinite(alpha_x[i]) || !std::isfinite(alpha_y[i])) return std::numeric_limits<double>::infinity();
  }
  double largest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      largest = std::max(largest, std::hypot(alpha_x[i] - alpha_x[j], alpha_y[i] - alpha_y[j]));
    }
  }
  return largest;
}

bool PositionsCheck::passes(const profiles::ProfileContext& context,
                            const std::vector<profiles::ProfileSpec>& mass) const {
  if (max_separation(context, mass) <= positions_.threshold) return true;
  ++rejections_;
  return false;
}

}  // namespace sublens::model
