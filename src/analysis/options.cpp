// The case keys of the analysis stage ([analysis]), declared once: unit, valid range, documentation
// and member. Defaults are the AnalysisOptions initialisers (options.hpp, which cites them).
#include "analysis/options.hpp"

#include <string>
#include <vector>

#include "core/option_spec.hpp"

namespace lungdose::analysis {

using namespace spec;

namespace {

Table<AnalysisOptions> make_table() {
  using O = AnalysisOptions;
  Table<O> t;
  t.real("analysis.spect_fwhm_mm", unit::mm, closed(0, 50), &O::spect_fwhm,
         "Resolution (FWHM) of the simulated SPECT image; 0 = no blur");
  t.choice("analysis.alveolar_placement", {std::begin(kAlveolarPlacementNames), std::end(kAlveolarPlacementNames)},
           &O::alveolar_placement,
           "Where an alveolar deposit's mass goes on the voxel grid (shells, region mask, SPECT): "
           "spread over its cluster's voxels by gas fraction, or at the voxel of its deposition point");
  t.integer("analysis.size_bins", 4, 200, &O::size_bins,
            "Number of logarithmic diameter bins of the inhaled and deposited size distributions in the report");
  return t;
}

}  // namespace

const Table<AnalysisOptions>& option_keys() {
  static const Table<AnalysisOptions> table = make_table();
  return table;
}

void AnalysisOptions::validate() const { option_keys().validate(*this, "analysis"); }

}  // namespace lungdose::analysis
