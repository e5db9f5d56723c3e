// Case file section [analysis]: tallies, simulated SPECT and reports (DESIGN 3.6).
#include <fmt/format.h>

#include "analysis/options.hpp"
#include "config/schema.hpp"
#include "core/units.hpp"

namespace lungdose::config {

using namespace lungdose::units;

void add_analysis_keys(Schema& s) {
  // Clinical SPECT of inhaled aerosol resolves about 10-15 mm FWHM (issue 6; SPECT deposition protocol of
  // Fleming et al. 2012, J Aerosol Med Pulm Drug Deliv 25 Suppl 1:S29 [check the figure]); 12 mm is the
  // middle of that range.
  s.keys.push_back(real_key("analysis.spect_fwhm_mm", "mm", kMillimetre, 0, 50, 12,
                            "Resolution (FWHM) of the simulated SPECT image; 0 = no blur",
                            [](CaseConfig& c) -> double& { return c.analysis.spect_fwhm; }));
  // Clinical SPECT reconstructs on voxels of about 4-5 mm (a 128^2 matrix over a 50-60 cm field of view).
  s.keys.push_back(real_key("analysis.spect_voxel_mm", "mm", kMillimetre, 0, 20, 4,
                            "Voxel edge of the simulated SPECT images: blocks of subject voxels nearest this size "
                            "(0.6 mm CT -> 4.2 mm); 0 = the subject's grid",
                            [](CaseConfig& c) -> double& { return c.analysis.spect_voxel; }));
  // "cluster": expectation of the reference model's uniform random point in the cluster (Grill et al.).
  s.keys.push_back(
      choice_key("analysis.alveolar_placement", {"cluster", "point"}, "cluster",
                 "Where an alveolar deposit's mass goes on the voxel grid (shells, region mask, SPECT): "
                 "spread over its cluster's voxels by gas fraction, or at the voxel of its deposition point",
                 [](CaseConfig& c, int i) { c.analysis.alveolar_placement = analysis::AlveolarPlacement(i); }));
  s.keys.push_back(
      int_key("analysis.size_bins", 4, 200, 40,
              "Number of logarithmic diameter bins of the inhaled and deposited size distributions in the report",
              [](CaseConfig& c, std::int64_t v) { c.analysis.size_bins = int(v); }));
  // Heyder et al. 1975/1986 measured 1 - C_exh / C_inh over breaths once the breathing was steady.
  s.keys.push_back(
      int_key("analysis.steady_state_breaths", 0, 100, 0,
              "Breaths pooled into the steady-state per-breath deposition fraction (deposition.per_breath): 0 = automatic, "
              "the last breaths that agree within their standard errors; n = the last n breaths (at most breathing.number_of_breaths)",
              [](CaseConfig& c, std::int64_t v) { c.analysis.steady_state_breaths = int(v); }));
  s.checks.push_back({"analysis.steady_state_breaths", [](const CaseConfig& c, std::vector<std::string>& p) {
                        const int n = c.analysis.steady_state_breaths;
                        if (c.flow.breathing.pattern != flow::BreathingPatternKind::Table && n > c.flow.breathing.number_of_breaths)
                          p.push_back(fmt::format("analysis.steady_state_breaths = {}: more than the breaths simulated "
                                                  "(breathing.number_of_breaths = {}; valid: 0 to {})",
                                                  n, c.flow.breathing.number_of_breaths, c.flow.breathing.number_of_breaths));
                      }});
}

}  // namespace lungdose::config
