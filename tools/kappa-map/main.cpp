// bin/kappa-map: particles (or the exact projection of the 3-D model) + a line of sight +
// redshifts -> convergence maps of stars, dark matter and their sum (FITS KAPPA_STARS,
// KAPPA_DARK, KAPPA_TOTAL; an optional wide coarse grid as KAPPA_*_WIDE), and a JSON report
// of the targets the paper's galaxy is tuned to.
#include <iostream>
#include <optional>
#include <sstream>

#include "cli/tool.hpp"
#include "core/error.hpp"
#include "cosmology/cosmology.hpp"
#include "io/atomic_output.hpp"
#include "io/fits.hpp"
#include "io/json.hpp"
#include "particles/galaxy_model.hpp"
#include "particles/kappa_map.hpp"
#include "particles/particle_table.hpp"
#include "particles/smoothing.hpp"
#include "particles/targets.hpp"

namespace {

using namespace sublens;

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::stringstream stream(text);
  for (std::string part; std::getline(stream, part, separator);) parts.push_back(part);
  return parts;
}

Eigen::Vector3d parse_vector(const std::string& text) {
  const auto parts = split(text, ',');
  Eigen::Vector3d v;
  bool ok = parts.size() == 3;
  for (std::size_t i = 0; ok && i < 3; ++i) {
    try {
      std::size_t used = 0;
      v[i] = std::stod(parts[i], &used);
      ok = used == parts[i].size();
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok) {
    throw core::InputError(core::Location{"--line-of-sight", ""}, "not a vector", text, "x,y,z");
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  cli::Tool tool("kappa-map",
                 "Convergence maps (stars, dark matter, total) of particles or of the exact "
                 "projection of a 3-D galaxy model, and the measured lens targets",
                 argc, argv, cli::Tool::Output::kOptional);
  std::string particles_path, model_path, projection_names, projections_path = "experiments/projections.json";
  std::string line_of_sight_text, kernel_name = "bspline3d", cosmology_name = "planck15";
  std::string report_path;
  double roll = 0.0, z_lens = 0.2, z_source = 2.5, pixel_scale = 0.02;
  double outer_pixel_scale = 0.0;
  int size = 500, outer_size = 0;
  bool analytic = false, report = false;
  particles::SmoothingSettings smoothing;
  particles::MapSettings map_settings;
  auto& app = tool.app();
  app.add_option("particles", particles_path, "particle table (FITS PARTICLES; '-' for stdin)");
  app.add_option("--model", model_path, "galaxy model JSON (needed by --analytic)");
  app.add_flag("--analytic", analytic, "project the 3-D model exactly instead of particles");
  auto* projection = app.add_option("--projection", projection_names,
                                    "projection name(s) from --projections, comma-separated "
                                    "(maps need exactly one)");
  app.add_option("--projections", projections_path, "projections JSON")->capture_default_str();
  app.add_option("--line-of-sight", line_of_sight_text,
                 "direction x,y,z from the galaxy to the observer (galaxy frame)")
      ->excludes(projection);
  app.add_option("--roll", roll, "roll of the sky axes about --line-of-sight, degrees")
      ->capture_default_str();
  app.add_option("--zl", z_lens, "lens redshift")->capture_default_str();
  app.add_option("--zs", z_source, "source redshift")->capture_default_str();
  app.add_option("--cosmology", cosmology_name, "planck15 or flat-67.7-0.307")->capture_default_str();
  app.add_option("--pixel-scale", pixel_scale, "arcsec per pixel")->capture_default_str();
  app.add_option("--size", size, "pixels per side")->capture_default_str();
  app.add_option("--outer-pixel-scale", outer_pixel_scale,
                 "arcsec per pixel of a second, wide grid (KAPPA_*_WIDE), e.g. 0.5 for the MGE "
                 "out to 50 arcsec");
  app.add_option("--outer-size", outer_size, "pixels per side of the wide grid");
  app.add_option("--kernel", kernel_name,
                 "bspline3d (line-of-sight projection of the 3-D cubic B-spline, the paper's "
                 "text) or glamer2d (GLAMER's 2-D spline of radius 2h)")
      ->capture_default_str();
  app.add_option("--star-neighbours", smoothing.star_neighbours, "k for stars")->capture_default_str();
  app.add_option("--dark-neighbours", smoothing.dark_neighbours, "k for dark matter")
      ->capture_default_str();
  app.add_flag("--report", report, "print the measured targets as JSON on stdout");
  app.add_option("--report-file", report_path, "write the report JSON here instead of stdout");

  return tool.run([&] {
    const std::string& output = tool.common().output;
    if (!report_path.empty()) report = true;
    if (output.empty() && !report) {
      throw core::InputError(core::Location{}, "nothing to do", "no -o and no --report",
                             "-o maps.fits and/or --report");
    }
    if (analytic && !particles_path.empty()) {
      throw core::InputError(core::Location{}, "--analytic takes no particle file",
                             particles_path, "either a particle file or --analytic --model");
    }
    if (!analytic && particles_path.empty()) {
      throw core::InputError(core::Location{}, "no particles", "",
                             "a particle table, or --analytic --model galaxy.json");
    }
    if (analytic && model_path.empty()) {
      throw core::InputError(core::Location{"--analytic", ""}, "needs --model", "", "--model galaxy.json");
    }
    map_settings.kernel = particles::kernel_by_name(kernel_name);
    if (!(pixel_scale > 0.0) || size < 1) {
      throw core::InputError(core::Location{"--pixel-scale/--size", ""}, "empty grid",
                             core::to_string_exact(pixel_scale) + "\" x " + std::to_string(size),
                             "pixel scale > 0 and size >= 1");
    }
    const bool wide = outer_pixel_scale > 0.0 || outer_size > 0;
    if (wide && (!(outer_pixel_scale > 0.0) || outer_size < 1)) {
      throw core::InputError(core::Location{"--outer-pixel-scale/--outer-size", ""},
                             "the wide grid needs both", core::to_string_exact(outer_pixel_scale) +
                                 "\" x " + std::to_string(outer_size),
                             "pixel scale > 0 and size >= 1");
    }
    if (!(z_source > z_lens) || !(z_lens > 0.0)) {
      throw core::InputError(core::Location{"--zl/--zs", ""}, "redshifts out of order",
                             core::to_string_exact(z_lens) + ", " + core::to_string_exact(z_source),
                             "0 < zl < zs");
    }

    // Lines of sight.
    std::vector<particles::LineOfSight> sights;
    if (!line_of_sight_text.empty()) {
      sights.push_back(particles::LineOfSight::from_vector(parse_vector(line_of_sight_text), roll,
                                                           "--line-of-sight"));
    } else {
      if (projection_names.empty()) {
        throw core::InputError(core::Location{}, "no line of sight", "",
                               "--projection p1 or --line-of-sight x,y,z");
      }
      io::InputFile projections(projections_path);
      tool.record_input(projections_path, projections.local_path());
      for (const auto& name : split(projection_names, ',')) {
        sights.push_back(particles::read_projection(projections.local_path(), name));
      }
    }
    if (!output.empty() && sights.size() != 1) {
      throw core::InputError(core::Location{"--projection", ""}, "maps need one projection",
                             projection_names, "one name (several are fine with --report alone)");
    }

    const cosmology::Cosmology cosmo = cosmology::cosmology_by_name(cosmology_name);
    const particles::LensUnits units{cosmo.kpc_per_arcsec(z_lens),
                                     cosmo.sigma_crit_msun_per_kpc2(z_lens, z_source)};
    // The paper's m200 uses rho_crit at z = 0 (notes/cosmology-mge.md §C.2).
    const double rho_crit0 = cosmo.critical_density_msun_per_kpc3(0.0);

    std::optional<particles::GalaxyModel> model;
    if (!model_path.empty()) {
      io::InputFile model_file(model_path);
      tool.record_input(model_path, model_file.local_path());
      model = particles::read_galaxy_model(model_file.local_path());
    }
    particles::Particles parts;
    std::vector<double> h;
    if (!analytic) {
      io::InputFile input(particles_path);
      tool.record_input(particles_path, input.local_path());
      parts = particles::read_particles(input.local_path(), particles_path);
      if (parts.smoothing.empty()) {
        tool.progress("smoothing lengths for " + std::to_string(parts.size()) + " particles");
        h = particles::smoothing_lengths(parts, smoothing, tool.common().threads, particles_path);
      } else {
        h = parts.smoothing;
      }
    }

    auto make_maps = [&](const particles::LineOfSight& los, const particles::MapGrid& grid) {
      return analytic ? particles::kappa_maps_of_model(*model, los, units, grid)
                      : particles::kappa_maps_of_particles(parts, h, los, units, grid, map_settings,
                                                           tool.common().threads);
    };
    const particles::MapGrid grid{size, size, pixel_scale};

    io::Json report_json = io::make_document("sublens.galaxy-report", 1);
    report_json["provenance"] = tool.provenance().to_json();
    report_json["source"] = analytic ? "analytic" : "particles";
    report_json["redshifts"] = {{"lens", z_lens}, {"source", z_source}};
    report_json["units"] = {{"cosmology", cosmology_name},
                            {"kpc_per_arcsec", units.kpc_per_arcsec},
                            {"sigma_crit_msun_per_kpc2", units.sigma_crit_msun_per_kpc2},
                            {"rho_crit_z0_msun_per_kpc3", rho_crit0}};
    if (report) {
      // m200 is a diagnostic of the host (paper §2.1); the lensing needs only the maps.
      const std::optional<particles::Overdensity> host =
          analytic ? std::optional(particles::m200_of_model(*model, rho_crit0))
                   : particles::m200_of_particles(parts, rho_crit0);
      if (host) {
        report_json["host"] = {{"m200_msun", host->m200_msun},
                               {"log10_m200", std::log10(host->m200_msun)},
                               {"r200_kpc", host->r200_kpc},
                               {"definition", "200 rho_crit(z=0), sphere about the origin"}};
      } else {
        report_json["host"] = {{"m200_msun", nullptr}, {"log10_m200", nullptr}, {"r200_kpc", nullptr},
                               {"definition", "200 rho_crit(z=0), sphere about the origin"},
                               {"note", "the particles end inside r200: their mean density never falls "
                                        "below 200 rho_crit"}};
        std::cerr << "kappa-map: warning: " << particles_path << ": no m200 (the particles end inside r200, "
                  << "their mean density never falls below 200 rho_crit); the maps do not need it\n";
      }
      if (!analytic) {
        report_json["particles"] = {
            {"stars", parts.indices_of(particles::Species::kStars).size()},
            {"dark", parts.indices_of(particles::Species::kDark).size()},
            {"kernel", particles::kernel_name(map_settings.kernel)},
            {"pixel_scale_arcsec", pixel_scale},
            {"size_pixels", size}};
      }
    }

    particles::TargetSettings target_settings;
    io::Json projections_json = io::Json::object();
    std::optional<particles::KappaMaps> maps;
    for (const auto& los : sights) {
      if (!output.empty() || !analytic) {
        tool.progress("maps for " + los.name);
        maps = make_maps(los, grid);
      }
      if (!report) continue;
      const particles::KappaField field =
          analytic ? particles::field_of_model(*model, los, units)
                   : particles::field_of_maps(*maps, grid);
      io::Json entry = particles::to_json(particles::measure_projection(field, target_settings),
                                          target_settings);
      entry["line_of_sight"] = {{"theta_deg", los.theta_deg},
                                {"phi_deg", los.phi_deg},
                                {"roll_deg", los.roll_deg}};
      projections_json[los.name] = entry;
    }

    if (!output.empty()) {
      const auto& los = sights.front();
      std::vector<io::FitsKeyword> keys{
          {"ZLENS", z_lens, "lens redshift"},
          {"ZSOURCE", z_source, "source redshift"},
          {"PROJNAME", los.name, "line of sight"},
          {"LOSTHETA", los.theta_deg, "deg, polar angle of the line of sight"},
          {"LOSPHI", los.phi_deg, "deg, azimuth of the line of sight"},
          {"LOSROLL", los.roll_deg, "deg, roll of the sky axes"},
          {"KPCARCS", units.kpc_per_arcsec, "kpc per arcsec at ZLENS"},
          {"SIGCRIT", units.sigma_crit_msun_per_kpc2, "Msun/kpc^2"},
          {"MAPSRC", std::string(analytic ? "analytic" : "particles"), "how the map was made"},
          {"KERNEL", std::string(analytic ? "none" : particles::kernel_name(map_settings.kernel)),
           "particle kernel"},
          {"NSMOOTHS", static_cast<long long>(smoothing.star_neighbours), "stars: k-th neighbour"},
          {"NSMOOTHD", static_cast<long long>(smoothing.dark_neighbours), "dark: k-th neighbour"}};
      io::AtomicOutput out(output);
      {
        io::FitsWriter writer(out.temp_path(), tool.provenance(), output);
        writer.add_image("KAPPA_STARS", maps->stars, "", pixel_scale, keys);
        writer.add_image("KAPPA_DARK", maps->dark, "", pixel_scale, keys);
        writer.add_image("KAPPA_TOTAL", maps->total(), "", pixel_scale, keys);
        if (wide) {
          tool.progress("wide grid");
          const particles::KappaMaps outer =
              make_maps(los, particles::MapGrid{outer_size, outer_size, outer_pixel_scale});
          writer.add_image("KAPPA_STARS_WIDE", outer.stars, "", outer_pixel_scale, keys);
          writer.add_image("KAPPA_DARK_WIDE", outer.dark, "", outer_pixel_scale, keys);
          writer.add_image("KAPPA_TOTAL_WIDE", outer.total(), "", outer_pixel_scale, keys);
        }
        writer.close();
      }
      out.commit();
    }
    if (report) {
      report_json["projections"] = projections_json;
      if (report_path.empty()) {
        std::cout << report_json.dump(2) << std::endl;
      } else {
        io::write_json(report_path, report_json);
      }
    }
  });
}
