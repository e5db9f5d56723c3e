#include "tree/options.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/units.hpp"
#include "geometry/lobe.hpp"

namespace lungdose::tree {

void TreeOptions::validate() const {
  using namespace lungdose::units;
  std::vector<std::string> problems;
  // Check a value (given in SI) against [lo, hi] stated in the key's unit.
  auto check = [&](const char* key, double si, double factor, double lo, double hi, const char* unit) {
    const double v = si / factor;
    if (!std::isfinite(v) || v < lo || v > hi)
      problems.push_back(fmt::format("tree.{} = {:g} is outside [{:g}, {:g}] {}", key, v, lo, hi, unit));
  };
  check("cluster_volume_mm3", cluster_volume, kCubicMillimetre, 20, 20000, "mm3");
  check("branch_fraction", branch_fraction, 1, 0.1, 0.9, "");
  check("length_limit_mm", length_limit, kMillimetre, 0.1, 10, "mm");
  check("angle_limit_deg", angle_limit, kDegree, 10, 90, "deg");
  check("diameter_ratio", diameter_ratio, 1, 1.01, 2, "");
  check("terminal_diameter_mm", terminal_diameter, kMillimetre, 0.2, 2, "mm");
  check("trachea_diameter_mm", trachea_diameter, kMillimetre, 8, 30, "mm");
  check("trachea_length_mm", trachea_length, kMillimetre, 50, 200, "mm");
  check("right_main_diameter_mm", right_main_diameter, kMillimetre, 6, 25, "mm");
  check("right_main_length_mm", right_main_length, kMillimetre, 5, 80, "mm");
  check("right_main_angle_deg", right_main_angle, kDegree, 0, 80, "deg");
  check("left_main_diameter_mm", left_main_diameter, kMillimetre, 6, 25, "mm");
  check("left_main_length_mm", left_main_length, kMillimetre, 5, 100, "mm");
  check("left_main_angle_deg", left_main_angle, kDegree, 0, 80, "deg");
  check("central_airways_unit_mm", central_airways_unit, kMillimetre, 1e-3, 1e4, "mm");
  for (int l = 0; l < 5; ++l)
    if (segments[l] < 1 || segments[l] > 8)
      problems.push_back(fmt::format("tree.segments_{} = {} is outside [1, 8]", geometry::kLobeNames[l], segments[l]));
  if (airway_mask_label < 0 || airway_mask_label > 2147483647)
    problems.push_back(fmt::format("tree.airway_mask_label = {} is outside [0, 2147483647]", airway_mask_label));
  if (!central_airways.empty() && !airway_mask.empty())
    problems.push_back(fmt::format("tree.central_airways = \"{}\" and tree.airway_mask = \"{}\": give one source of "
                                   "central airways, not both",
                                   central_airways, airway_mask));
  if (right_main_diameter > trachea_diameter || left_main_diameter > trachea_diameter)
    problems.push_back(fmt::format(
        "tree.right_main_diameter_mm = {:g} / tree.left_main_diameter_mm = {:g}: a main bronchus may not be wider "
        "than the trachea (tree.trachea_diameter_mm = {:g})",
        right_main_diameter / kMillimetre, left_main_diameter / kMillimetre, trachea_diameter / kMillimetre));
  if (!problems.empty()) {
    std::string msg = "invalid tree options:";
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }
}

}  // namespace lungdose::tree
