#pragma once
/// Particle size distributions (docs/MODEL_particles.md section 1; Hinds 1999, Aerosol Technology, ch. 4).
///  - Log-normal: ln d ~ N(ln median, ln GSD). Every moment-weighted version of a log-normal is
///    log-normal with the same GSD; Hatch & Choate (1929): the median of the q-th moment distribution
///    is CMD exp(q ln^2 GSD), so MMD = CMD exp(3 ln^2 GSD) and the diameter of average mass is
///    CMD exp(1.5 ln^2 GSD).
///  - A discrete size table (aerodynamic diameter, mass fraction); src/io/input_tables.hpp reads it from CSV.
#include <string>
#include <string_view>

#include "aerosol/options.hpp"
#include "core/rng.hpp"

namespace lungdose::aerosol {

/// Median of the q-th moment distribution of a log-normal with count median `cmd` (Hatch-Choate).
/// q = 0: count median, 1: length, 2: surface, 3: mass median. [m]
double hatch_choate_median(double cmd, double gsd, double q);

/// Count median diameter of a log-normal whose mass median is `mmd` (Hatch-Choate, q = 3). [m]
double count_median_from_mass_median(double mmd, double gsd);

/// Diameter of average mass, (mean of d^3)^(1/3) of the count distribution, from the mass median:
/// d_mbar = MMD exp(-1.5 ln^2 GSD) (Hatch-Choate). [m]
double average_mass_diameter_from_mass_median(double mmd, double gsd);

/// One draw of a log-normal: median * GSD^z with z a standard normal from `rng` (two uniform draws).
double sample_lognormal(double median, double gsd, Rng& rng);

/// Check a table: same lengths, diameters in (0, 100] um, fractions >= 0 and finite with a positive
/// and finite sum. Throws InputError naming `source` and the first bad row.
void check_size_table(const SizeTable& table, std::string_view source);

}  // namespace lungdose::aerosol
