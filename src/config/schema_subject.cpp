// Case file section [subject]: where the lungs come from (DESIGN 3.1).
#include <fmt/format.h>

#include <cmath>

#include "config/schema.hpp"
#include "core/units.hpp"
#include "geometry/lobe.hpp"

namespace lungdose::config {

using namespace lungdose::units;

void add_subject_keys(Schema& s) {
  s.keys.push_back(choice_key("subject.source", {"synthetic", "label_image", "surfaces"}, "synthetic",
                              "Where the lungs come from: the built-in synthetic adult, a lobe label image, or one STL surface per lobe",
                              [](CaseConfig& c, int i) { c.subject.source = geometry::SubjectSource(i); }));
  s.keys.push_back(choice_key("subject.posture", {"upright", "supine"}, "upright",
                              "Posture during inhalation; sets the gravity direction (upright: -z, supine: +y in LPS)",
                              [](CaseConfig& c, int i) { c.subject.posture = geometry::Posture(i); }));
  s.keys.push_back(string_key("subject.name", "synthetic-adult", "Subject id for reports",
                              [](CaseConfig& c) -> std::string& { return c.subject.name; }));
  s.keys.push_back(real_key("subject.synthetic.height_cm", "cm", kCentimetre, 140, 210, 175,
                            "Body height of the synthetic adult; scales the lung shape (the gas volume is set separately)",
                            [](CaseConfig& c) -> double& { return c.subject.synthetic.height; }));
  s.keys.push_back(real_key("subject.synthetic.gas_volume_mL", "mL", kMillilitre, 1000, 8000, 3500,
                            "Gas volume of the synthetic lungs at the imaged state (mean tidal breath-hold: FRC about 3.3 L plus half a tidal volume)",
                            [](CaseConfig& c) -> double& { return c.subject.synthetic.gas_volume; }));
  s.keys.push_back(real_key("subject.synthetic.voxel_size_mm", "mm", kMillimetre, 0.5, 8, 2,
                            "Voxel edge of the synthetic label image",
                            [](CaseConfig& c) -> double& { return c.subject.synthetic.voxel_size; }));
  // Yamada et al. 2020, Respiration 99:598, Table 3 (supine means; data/reference/lobar_volume_fractions.csv).
  const double yamada[5] = {17.9, 9.3, 26.5, 23.1, 23.2};
  for (int i = 0; i < 5; ++i) {
    const std::string lobe(geometry::kLobeNames[i]);
    s.keys.push_back(real_key("subject.synthetic.fraction_" + lobe + "_pct", "%", 0.01, 3, 50, yamada[i],
                              "Target " + lobe + " share of the synthetic lung volume (default: Yamada 2020 healthy mean)",
                              [i](CaseConfig& c) -> double& { return c.subject.synthetic.lobe_fraction_target[i]; }));
  }
  s.checks.push_back({"subject.synthetic.fraction_RUL_pct", [](const CaseConfig& c, std::vector<std::string>& p) {
                        double sum = 0;
                        for (double f : c.subject.synthetic.lobe_fraction_target) sum += f;
                        if (std::fabs(sum - 1.0) > 0.005)
                          p.push_back(fmt::format("subject.synthetic.fraction_*_pct sum to {:.2f}: the five lobar fractions must sum to 100 (within 0.5, %)", sum * 100));
                      }});
  s.keys.push_back(string_key("subject.label_image", "",
                              "Lobe label image (.nii, .nii.gz, .nrrd, .seg.nrrd, .mha, .mhd) for source = \"label_image\"; relative to the case file",
                              [](CaseConfig& c) -> std::string& { return c.subject.label_image; }));
  // TotalSegmentator (v2, task "total") lobe labels: 10 LUL, 11 LLL, 12 RUL, 13 RML, 14 RLL.
  const int totalseg[5] = {12, 13, 14, 10, 11};
  for (int i = 0; i < 5; ++i) {
    const std::string lobe(geometry::kLobeNames[i]);
    s.keys.push_back(int_key("subject.label_map." + lobe, 1, 65535, totalseg[i],
                             "Label value of the " + lobe + " in the label image (default: TotalSegmentator v2)",
                             [lobe](CaseConfig& c, std::int64_t v) { c.subject.label_map[lobe] = int(v); }));
  }
  s.keys.push_back(choice_key(
      "subject.label_scheme", {"values", "cip"}, "values",
      "How the label image names the lobes: values = subject.label_map; cip = Chest Imaging Platform codes "
      "(type*256 + region): lobe regions 4-8 -> RUL, RML, RLL, LUL, LLL, or lung thirds (height bands): right "
      "upper/middle/lower third (12/13/14) -> RUL/RML/RLL, left upper and middle third (9, 10) -> LUL, left lower "
      "third (11) -> LLL",
      [](CaseConfig& c, int i) { c.subject.label_scheme = geometry::LabelScheme(i); }));
  s.checks.push_back({"subject.label_scheme", [totalseg](const CaseConfig& c, std::vector<std::string>& p) {
                        if (c.subject.label_scheme != geometry::LabelScheme::Cip) return;
                        for (int i = 0; i < 5; ++i) {
                          const std::string lobe(geometry::kLobeNames[i]);
                          const auto it = c.subject.label_map.find(lobe);
                          if (it != c.subject.label_map.end() && it->second != totalseg[i])
                            p.push_back(fmt::format("subject.label_map.{} = {}: the label map applies to "
                                                    "subject.label_scheme = \"values\" only (here \"cip\")",
                                                    lobe, it->second));
                        }
                      }});
  for (int i = 0; i < 5; ++i) {
    const std::string lobe(geometry::kLobeNames[i]);
    s.keys.push_back(string_key("subject.surfaces." + lobe, "",
                                "Closed STL surface (binary or ASCII) of the " + lobe + " for source = \"surfaces\"; relative to the case file",
                                [i](CaseConfig& c) -> std::string& { return c.subject.lobe_surfaces[i]; }));
  }
  s.keys.push_back(real_key("subject.surface_unit_mm", "mm", kMillimetre, 1e-3, 1e4, 1,
                            "Length of one STL coordinate unit (1: millimetres, 1000: metres)",
                            [](CaseConfig& c) -> double& { return c.subject.surface_unit; }));
  s.keys.push_back(real_key("subject.surface_voxel_size_mm", "mm", kMillimetre, 0.25, 8, 2,
                            "Voxel edge used to voxelise lobe surfaces",
                            [](CaseConfig& c) -> double& { return c.subject.surface_voxel_size; }));
  s.keys.push_back(string_key("subject.ct_image", "",
                              "Optional CT image in Hounsfield units on the label grid; gives the local gas fraction -HU/1000",
                              [](CaseConfig& c) -> std::string& { return c.subject.ct_image; }));
  s.keys.push_back(string_key("subject.region_mask", "",
                              "Optional region (e.g. disease) mask on the label grid; non-zero voxels belong to the region",
                              [](CaseConfig& c) -> std::string& { return c.subject.region_mask; }));
  s.keys.push_back(choice_key("subject.builtin_region", {"none", "basal_peripheral_lower_lobes"}, "none",
                              "Built-in region mask when no region_mask file is given: basal_peripheral_lower_lobes = lower-lobe voxels in shells 6-10 below the lobe's median height (typical of pulmonary fibrosis)",
                              [](CaseConfig& c, int i) { c.subject.builtin_region = geometry::BuiltinRegion(i); }));
  s.checks.push_back({"subject.label_image", [](const CaseConfig& c, std::vector<std::string>& p) {
                        if (c.subject.source == geometry::SubjectSource::LabelImage && c.subject.label_image.empty())
                          p.push_back("subject.label_image = \"\": required when subject.source = \"label_image\" (a file path)");
                        if (c.subject.source == geometry::SubjectSource::Surfaces)
                          for (int i = 0; i < 5; ++i)
                            if (c.subject.lobe_surfaces[i].empty())
                              p.push_back(fmt::format("subject.surfaces.{} = \"\": required when subject.source = \"surfaces\" (an STL path)",
                                                      geometry::kLobeNames[i]));
                      }});
}

}  // namespace lungdose::config
