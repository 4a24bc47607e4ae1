#include "particles/particle_table.hpp"

#include <cmath>

#include "core/error.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"

namespace sublens::particles {

void Particles::reserve(std::size_t n) {
  x.reserve(n);
  y.reserve(n);
  z.reserve(n);
  mass.reserve(n);
  type.reserve(n);
}

std::vector<std::size_t> Particles::indices_of(Species species) const {
  std::vector<std::size_t> indices;
  const auto wanted = static_cast<std::uint8_t>(species);
  for (std::size_t i = 0; i < size(); ++i) {
    if (type[i] == wanted) indices.push_back(i);
  }
  return indices;
}

double Particles::total_mass(Species species) const {
  const auto wanted = static_cast<std::uint8_t>(species);
  double total = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    if (type[i] == wanted) total += mass[i];
  }
  return total;
}

void validate_particles(const Particles& p, const std::string& label) {
  const core::Location where{label, kParticlesExtension};
  const std::size_t n = p.size();
  if (p.y.size() != n || p.z.size() != n || p.mass.size() != n || p.type.size() != n ||
      (!p.smoothing.empty() && p.smoothing.size() != n)) {
    throw core::InternalError("particle columns of different lengths");
  }
  if (n == 0) throw core::DataError(where, "the particle table is empty", "0 rows", "> 0 rows");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i])) {
      throw core::DataError(where, "non-finite position in row " + std::to_string(i + 1),
                            core::to_string_exact(p.x[i]) + "," + core::to_string_exact(p.y[i]) +
                                "," + core::to_string_exact(p.z[i]),
                            "finite X, Y, Z [kpc]");
    }
    if (!(p.mass[i] > 0.0) || !std::isfinite(p.mass[i])) {
      throw core::DataError(where, "non-positive or non-finite MASS in row " + std::to_string(i + 1),
                            core::to_string_exact(p.mass[i]), "a finite mass > 0 [Msun]");
    }
    if (p.type[i] != 0 && p.type[i] != 4) {
      throw core::DataError(where, "unknown TYPE in row " + std::to_string(i + 1),
                            std::to_string(p.type[i]), "0 (dark matter) or 4 (stars)");
    }
    if (!p.smoothing.empty() && (!(p.smoothing[i] > 0.0) || !std::isfinite(p.smoothing[i]))) {
      throw core::DataError(where, "non-positive or non-finite H in row " + std::to_string(i + 1),
                            core::to_string_exact(p.smoothing[i]), "a finite length > 0 [kpc]");
    }
  }
}

void write_particles(const std::string& path, const Particles& p,
                     const io::Provenance& provenance) {
  validate_particles(p, path);
  io::Table table;
  table.columns.push_back({"X", "kpc", p.x, false});
  table.columns.push_back({"Y", "kpc", p.y, false});
  table.columns.push_back({"Z", "kpc", p.z, false});
  table.columns.push_back({"MASS", "Msun", p.mass, false});
  table.columns.push_back({"TYPE", "", std::vector<double>(p.type.begin(), p.type.end()), true});
  if (!p.smoothing.empty()) table.columns.push_back({"H", "kpc", p.smoothing, false});
  io::AtomicOutput output(path);
  {
    io::FitsWriter writer(output.temp_path(), provenance, path);
    writer.add_table(kParticlesExtension, table,
                     {{"NDARK", static_cast<long long>(p.indices_of(Species::kDark).size()),
                       "dark-matter particles (TYPE 0)"},
                      {"NSTAR", static_cast<long long>(p.indices_of(Species::kStars).size()),
                       "star particles (TYPE 4)"}});
    writer.close();
  }
  output.commit();
}

Particles read_particles(const std::string& local_path, const std::string& label) {
  const io::FitsReader reader(local_path, label);
  if (!reader.has_hdu(kParticlesExtension)) {
    throw core::DataError(core::Location{label, ""}, "no PARTICLES table", reader.describe_extensions(),
                          "a binary table PARTICLES (X, Y, Z, MASS, TYPE[, H])");
  }
  io::Table table = reader.read_table(kParticlesExtension, {"X", "Y", "Z", "MASS", "TYPE"});
  Particles p;
  p.x = std::move(table.columns[0].values);
  p.y = std::move(table.columns[1].values);
  p.z = std::move(table.columns[2].values);
  p.mass = std::move(table.columns[3].values);
  const auto& types = table.columns[4].values;
  p.type.resize(types.size());
  const core::Location where{label, kParticlesExtension};
  for (std::size_t i = 0; i < types.size(); ++i) {
    const double t = types[i];
    if (!(t == 0.0 || t == 4.0)) {
      throw core::DataError(where, "unknown TYPE in row " + std::to_string(i + 1),
                            core::to_string_exact(t), "0 (dark matter) or 4 (stars)");
    }
    p.type[i] = static_cast<std::uint8_t>(t);
  }
  // H is optional. FitsReader has no column listing, so ask for H alone and treat "missing
  // column H" as absent (any other failure still propagates).
  try {
    io::Table smoothing = reader.read_table(kParticlesExtension, {"H"});
    p.smoothing = std::move(smoothing.columns[0].values);
  } catch (const core::DataError& error) {
    if (std::string(error.what()).find("missing column H") == std::string::npos) throw;
  }
  validate_particles(p, label);
  return p;
}

}  // namespace sublens::particles
