#include "analysis/options.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace lungdose::analysis {

void AnalysisOptions::validate() const {
  std::vector<std::string> problems;
  if (!(std::isfinite(spect_fwhm) && spect_fwhm >= 0 && spect_fwhm <= 50e-3))
    problems.push_back(fmt::format("analysis.spect_fwhm = {} m is outside [0, 0.05] m", spect_fwhm));
  if (!(std::isfinite(spect_voxel) && spect_voxel >= 0 && spect_voxel <= 20e-3))
    problems.push_back(fmt::format("analysis.spect_voxel = {} m is outside [0, 0.02] m", spect_voxel));
  if (alveolar_placement != AlveolarPlacement::Cluster && alveolar_placement != AlveolarPlacement::Point)
    problems.push_back(
        fmt::format("analysis.alveolar_placement = {} is not one of cluster (0), point (1)", int(alveolar_placement)));
  if (size_bins < 4 || size_bins > 200)
    problems.push_back(fmt::format("analysis.size_bins = {} is outside [4, 200]", size_bins));
  if (steady_state_breaths < 0 || steady_state_breaths > 100)
    problems.push_back(fmt::format("analysis.steady_state_breaths = {} is outside [0, 100]", steady_state_breaths));
  if (!problems.empty()) {
    std::string msg = "invalid analysis options:";
    for (const auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }
}

}  // namespace lungdose::analysis
