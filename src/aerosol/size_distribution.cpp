#include "aerosol/size_distribution.hpp"

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/units.hpp"

namespace lungdose::aerosol {

double hatch_choate_median(double cmd, double gsd, double q) {
  const double l = std::log(gsd);
  return cmd * std::exp(q * l * l);
}

double count_median_from_mass_median(double mmd, double gsd) { return hatch_choate_median(mmd, gsd, -3.0); }

double average_mass_diameter_from_mass_median(double mmd, double gsd) { return hatch_choate_median(mmd, gsd, -1.5); }

double sample_lognormal(double median, double gsd, Rng& rng) { return median * std::exp(std::log(gsd) * rng.normal()); }

void check_size_table(const SizeTable& t, std::string_view source) {
  LD_CHECK_INPUT(!t.aerodynamic_diameter.empty(), "{}: the size table has no rows (need diameter_um,mass_fraction rows)",
                 source);
  LD_CHECK_INPUT(t.aerodynamic_diameter.size() == t.mass_fraction.size(),
                 "{}: the size table has {} diameters but {} mass fractions", source, t.aerodynamic_diameter.size(),
                 t.mass_fraction.size());
  double sum = 0;
  for (std::size_t i = 0; i < t.aerodynamic_diameter.size(); ++i) {
    const double d = t.aerodynamic_diameter[i], f = t.mass_fraction[i];
    LD_CHECK_INPUT(std::isfinite(d) && d > 0 && d <= 1e-4, "{}: row {}: diameter_um = {} is outside (0, 100] um", source,
                   i + 1, d / units::kMicrometre);
    LD_CHECK_INPUT(std::isfinite(f) && f >= 0, "{}: row {}: mass_fraction = {} must be >= 0", source, i + 1, f);
    sum += f;
  }
  LD_CHECK_INPUT(sum > 0, "{}: the mass fractions sum to 0: the size table cannot be normalised", source);
  LD_CHECK_INPUT(std::isfinite(sum),
                 "{}: the mass fractions sum to {} (beyond the largest number): the size table cannot be normalised; give fractions "
                 "(any non-negative weights that sum to a finite number)",
                 source, sum);
}

}  // namespace lungdose::aerosol
