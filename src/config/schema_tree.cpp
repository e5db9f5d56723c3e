// Case file section [tree]: central airways and space-filling growth (DESIGN 3.2). Every default
// cites its source; the same values stand in src/tree/options.hpp. Ranges match TreeOptions::validate().
#include "config/schema.hpp"
#include "core/units.hpp"
#include "geometry/lobe.hpp"

namespace lungdose::config {

using namespace lungdose::units;

void add_tree_keys(Schema& s) {
  // --- seeds and clusters ---
  s.keys.push_back(real_key("tree.cluster_volume_mm3", "mm3", kCubicMillimetre, 20, 20000, 187,
                            "Target alveolar cluster volume; sets the number of seed points per lobe, lobe gas volume "
                            "/ this (Haefeli-Bleuer & Weibel 1988: mean acinus 187 mm3)",
                            [](CaseConfig& c) -> double& { return c.tree.cluster_volume; }));
  // --- space-filling growth ---
  s.keys.push_back(real_key("tree.branch_fraction", "", 1, 0.1, 0.9, 0.4,
                            "Fraction of the distance to its seed half's centre of mass a new branch grows (Tawhai et "
                            "al. 2000, 2004; Bordas et al. 2015: 0.4)",
                            [](CaseConfig& c) -> double& { return c.tree.branch_fraction; }));
  s.keys.push_back(real_key("tree.length_limit_mm", "mm", kMillimetre, 0.1, 10, 1.2,
                            "A grown branch shorter than this becomes terminal (Tawhai 2000/2004: 1.2-2 mm; 1.2 mm as "
                            "in Chaste's AirwayGenerator)",
                            [](CaseConfig& c) -> double& { return c.tree.length_limit; }));
  s.keys.push_back(real_key("tree.angle_limit_deg", "deg", kDegree, 10, 90, 60,
                            "Largest angle between a grown branch and its parent; wider branches are rotated back onto "
                            "it (Tawhai 2000/2004: 60 deg)",
                            [](CaseConfig& c) -> double& { return c.tree.angle_limit; }));
  // --- diameters ---
  s.keys.push_back(choice_key("tree.diameter_order", {"horsfield", "strahler"}, "horsfield",
                              "Order of the grown airways' diameter law D = D_root * ratio^(order - order_root) "
                              "(Horsfield et al. 1971; Tawhai 2004)",
                              [](CaseConfig& c, int i) { c.tree.diameter_order = tree::DiameterOrder(i); }));
  s.keys.push_back(choice_key("tree.diameter_law", {"terminal_anchored", "fixed_ratio"}, "terminal_anchored",
                              "terminal_anchored: per grown subtree the ratio that takes its central airway's diameter "
                              "to tree.terminal_diameter_mm at order 1; fixed_ratio: tree.diameter_ratio everywhere",
                              [](CaseConfig& c, int i) { c.tree.diameter_law = tree::DiameterLaw(i); }));
  s.keys.push_back(real_key("tree.diameter_ratio", "", 1, 1.01, 2, 1.15,
                            "Diameter ratio between successive orders for diameter_law = fixed_ratio (Horsfield et al. "
                            "1971: ~1.15 by Horsfield order, ~1.4 by Strahler order)",
                            [](CaseConfig& c) -> double& { return c.tree.diameter_ratio; }));
  s.keys.push_back(real_key("tree.terminal_diameter_mm", "mm", kMillimetre, 0.2, 2, 0.55,
                            "Terminal bronchiole diameter for diameter_law = terminal_anchored (middle of the 0.4-0.6 "
                            "mm range of DESIGN 3.2; Weibel 1963 model A generation 16: 0.60 mm)",
                            [](CaseConfig& c) -> double& { return c.tree.terminal_diameter; }));
  // --- central airway template ---
  s.keys.push_back(real_key("tree.trachea_diameter_mm", "mm", kMillimetre, 8, 30, 18,
                            "Trachea diameter of the central airway template (Weibel 1963 model A: 18 mm)",
                            [](CaseConfig& c) -> double& { return c.tree.trachea_diameter; }));
  s.keys.push_back(real_key("tree.trachea_length_mm", "mm", kMillimetre, 50, 200, 120,
                            "Trachea length of the template, above the carina (Weibel 1963 model A: 120 mm)",
                            [](CaseConfig& c) -> double& { return c.tree.trachea_length; }));
  s.keys.push_back(real_key("tree.right_main_diameter_mm", "mm", kMillimetre, 6, 25, 14,
                            "Right main bronchus diameter of the template (DESIGN 3.2; adult 14-15 mm)",
                            [](CaseConfig& c) -> double& { return c.tree.right_main_diameter; }));
  s.keys.push_back(real_key(
      "tree.right_main_length_mm", "mm", kMillimetre, 5, 80, 25,
      "Right main bronchus length of the template (adult 20-25 mm, Horsfield & Cumming 1968); tree_stats.json flags lungs that leave no room for it",
      [](CaseConfig& c) -> double& { return c.tree.right_main_length; }));
  s.keys.push_back(
      real_key("tree.right_main_angle_deg", "deg", kDegree, 0, 80, 25,
               "Angle of the right main bronchus to the tracheal axis in the template (adult about 25 deg, 20-30)",
               [](CaseConfig& c) -> double& { return c.tree.right_main_angle; }));
  s.keys.push_back(real_key("tree.left_main_diameter_mm", "mm", kMillimetre, 6, 25, 12,
                            "Left main bronchus diameter of the template (DESIGN 3.2; adult 12-13 mm)",
                            [](CaseConfig& c) -> double& { return c.tree.left_main_diameter; }));
  s.keys.push_back(real_key(
      "tree.left_main_length_mm", "mm", kMillimetre, 5, 100, 48,
      "Left main bronchus length of the template (adult 45-50 mm, Horsfield & Cumming 1968); tree_stats.json flags lungs that leave no room for it",
      [](CaseConfig& c) -> double& { return c.tree.left_main_length; }));
  s.keys.push_back(
      real_key("tree.left_main_angle_deg", "deg", kDegree, 0, 80, 45,
               "Angle of the left main bronchus to the tracheal axis in the template (adult about 45 deg, 40-50)",
               [](CaseConfig& c) -> double& { return c.tree.left_main_angle; }));
  // Boyden (1955) bronchopulmonary segments: RUL 3, RML 2, RLL 5, LUL 4, LLL 4.
  const int segments[5] = {3, 2, 5, 4, 4};
  for (int i = 0; i < 5; ++i) {
    const std::string lobe(geometry::kLobeNames[i]);
    s.keys.push_back(
        int_key("tree.segments_" + lobe, 1, 8, segments[i],
                "Segmental bronchi of the " + lobe + " in the template (Boyden 1955 bronchopulmonary segments)",
                [i](CaseConfig& c, std::int64_t v) { c.tree.segments[i] = int(v); }));
  }
  // --- imported central airways ---
  s.keys.push_back(
      string_key("tree.central_airways", "",
                 "Optional central airway centrelines with radii (.json as in docs/tree_import.md, or .vtp/.vtu lines "
                 "with a \"radius\" array); empty: fit the template; relative to the case file",
                 [](CaseConfig& c) -> std::string& { return c.tree.central_airways; }));
  s.keys.push_back(real_key("tree.central_airways_unit_mm", "mm", kMillimetre, 1e-3, 1e4, 1,
                            "Length of one coordinate unit of tree.central_airways (1: millimetres, 1000: metres); a "
                            "JSON file's own length_unit wins",
                            [](CaseConfig& c) -> double& { return c.tree.central_airways_unit; }));
  s.keys.push_back(string_key(
      "tree.airway_mask", "",
      "Optional CT airway lumen segmentation on the subject's grid (.nii, .nii.gz, .nrrd, .mha, .mhd); its centreline "
      "tree (TEASAR skeleton, Sato et al. 2000) becomes the central airways, cut where the lumen is under 1.5 voxels "
      "in radius; empty: none; relative to the case file",
      [](CaseConfig& c) -> std::string& { return c.tree.airway_mask; }));
  s.keys.push_back(int_key("tree.airway_mask_label", 0, 2147483647, 0,
                           "Lumen label in tree.airway_mask: 0 = every non-zero voxel (floating-point masks: > 0.5), "
                           "else the voxels of this value",
                           [](CaseConfig& c, std::int64_t v) { c.tree.airway_mask_label = v; }));
  s.checks.push_back({"tree.airway_mask", [](const CaseConfig& c, std::vector<std::string>& p) {
                        if (!c.tree.central_airways.empty() && !c.tree.airway_mask.empty())
                          p.push_back("tree.central_airways and tree.airway_mask are both set: give one source of "
                                      "central airways, not both");
                      }});
  s.checks.push_back(
      {"tree.right_main_diameter_mm", [](const CaseConfig& c, std::vector<std::string>& p) {
         if (c.tree.right_main_diameter > c.tree.trachea_diameter ||
             c.tree.left_main_diameter > c.tree.trachea_diameter)
           p.push_back(
               "tree.right_main_diameter_mm / tree.left_main_diameter_mm: a main bronchus may not be wider than "
               "the trachea (tree.trachea_diameter_mm)");
       }});
}

}  // namespace lungdose::config
