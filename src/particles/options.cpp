#include "particles/options.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/units.hpp"

namespace lungdose::particles {

void ParticleOptions::validate() const {
  std::vector<std::string> p;
  // key: case-file key; v: SI value; [lo, hi] in SI; scale: SI per unit of the key.
  auto range = [&](const char* key, double v, double lo, double hi, bool lo_open, const char* unit, double scale) {
    if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi))
      p.push_back(fmt::format("{} = {} is outside {}{}, {}] {}", key, v / scale, lo_open ? "(" : "[", lo / scale,
                              hi / scale, unit));
  };
  range("particles.seeding_rate_per_s", seeding_rate, 0, 1e8, true, "1/s", 1);
  range("particles.brownian_max_diameter_um", brownian_max_diameter, 0, 1e-4, false, "um", units::kMicrometre);
  range("particles.euler_step_us", euler_step, 0, 1e-2, true, "us", 1e-6);
  range("particles.max_radial_step", max_radial_step, 0, 2, true, "", 1);
  range("particles.max_brownian_step", max_brownian_step, 0, 1, true, "", 1);
  range("particles.flow_change_tolerance", flow_change_tolerance, 0, 1, true, "", 1);
  range("particles.max_step_s", max_step, 0, 100, true, "s", 1);
  range("particles.air_viscosity_Pa_s", air.viscosity, 0, 1e-3, true, "Pa s", 1);
  range("particles.air_density_kg_per_m3", air.density, 0, 100, false, "kg/m3", 1);
  range("particles.air_mean_free_path_um", air.mean_free_path, 0, 1e-5, false, "um", units::kMicrometre);
  range("particles.temperature_K", air.temperature, 0, 1000, true, "K", 1);
  range("particles.acinus.reference_volume_mm3", acinus.reference_volume, 0, 1e-5, true, "mm3", units::kCubicMillimetre);
  range("particles.acinus.path_length_mm", acinus.path_length, 0, 0.1, true, "mm", units::kMillimetre);
  range("particles.acinus.duct_diameter_entry_mm", acinus.duct_diameter_entry, 0, 0.01, true, "mm", units::kMillimetre);
  range("particles.acinus.duct_diameter_end_mm", acinus.duct_diameter_end, 0, 0.01, true, "mm", units::kMillimetre);
  range("particles.acinus.alveolus_volume_um3", acinus.alveolus_volume, 0, 1e-10, true, "um3", 1e-18);
  range("particles.acinus.dispersion_inspiration", acinus.dispersion_inspiration, 0, 10, false, "", 1);
  range("particles.acinus.dispersion_expiration", acinus.dispersion_expiration, 0, 10, false, "", 1);
  if (acinus.generations < 1 || acinus.generations > 20)
    p.push_back(fmt::format("particles.acinus.generations = {} is outside [1, 20]", acinus.generations));
  if (max_steps_per_particle < 1) p.push_back("particles.max_steps = 0 is outside [1, 1e12]");
  if (bifurcation_model == BifurcationModel::Table && bifurcation_table.empty() && bifurcation_table_file.empty())
    p.push_back("particles.bifurcation_table = \"\": required when particles.bifurcation_model = \"table\" (a CSV file)");
  if (!p.empty()) {
    std::string msg = "invalid particle options:";
    for (const auto& s : p) msg += "\n  " + s;
    throw InputError(msg);
  }
}

}  // namespace lungdose::particles
