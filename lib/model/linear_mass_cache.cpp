#include "model/linear_mass_cache.hpp"

namespace sublens::model {

namespace {

bool same_except_mass_to_light(const profiles::ProfileSpec& a, const profiles::ProfileSpec& b) {
  if (a.type != b.type || a.role != b.role || a.values.size() != b.values.size() || a.components != b.components)
    return false;
  for (const auto& [key, value] : a.values) {
    if (key == "mass_to_light") continue;
    auto found = b.values.find(key);
    if (found == b.values.end() || found->second != value) return false;
  }
  return true;
}

}  // namespace

bool is_linear_in_mass_to_light(const profiles::ProfileSpec& spec) {
  return spec.values.count("mass_to_light") &&
         (spec.type == "cored_sersic" || spec.type == "sersic" || spec.type == "mge");
}

LinearMassCache::LinearMassCache(const double* x, const double* y, std::size_t n) : x_(x, x + n), y_(y, y + n) {}

const LinearMassCache::Unit* LinearMassCache::unit(std::size_t index, const profiles::ProfileSpec& spec,
                                                   const profiles::ProfileContext& context) const {
  if (!is_linear_in_mass_to_light(spec)) return nullptr;
  Entry* entry = nullptr;
  {
    std::lock_guard<std::mutex> lock(entries_mutex_);
    while (entries_.size() <= index) entries_.push_back(std::make_unique<Entry>());
    entry = entries_[index].get();
  }
  std::call_once(entry->filled, [&] {
    entry->key = spec;
    entry->key.values["mass_to_light"] = 1.0;
    entry->unit.alpha_x.assign(x_.size(), 0.0);
    entry->unit.alpha_y.assign(x_.size(), 0.0);
    profiles::make_mass_profile(entry->key, context)
        ->add_deflections(x_.data(), y_.data(), x_.size(), entry->unit.alpha_x.data(), entry->unit.alpha_y.data());
  });
  return same_except_mass_to_light(spec, entry->key) ? &entry->unit : nullptr;
}

void LinearMassCache::add_deflections(const profiles::ProfileContext& context,
                                      const std::vector<profiles::ProfileSpec>& mass, double* alpha_x,
                                      double* alpha_y) const {
  const std::size_t n = x_.size();
  for (std::size_t i = 0; i < mass.size(); ++i) {
    if (const Unit* cached = unit(i, mass[i], context)) {
      const double psi = mass[i].values.at("mass_to_light");
      for (std::size_t k = 0; k < n; ++k) {
        alpha_x[k] += psi * cached->alpha_x[k];
        alpha_y[k] += psi * cached->alpha_y[k];
      }
    } else {
      profiles::make_mass_profile(mass[i], context)->add_deflections(x_.data(), y_.data(), n, alpha_x, alpha_y);
    }
  }
}

}  // namespace sublens::model
