#pragma once
/// The pipeline: runs the stages on a case in order, writes each stage's outputs and the run's
/// manifest summary.json. Used by the CLI (run, subject, ...) and the study runner.
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerosol/aerosol.hpp"
#include "analysis/tallies.hpp"
#include "config/case_config.hpp"
#include "flow/solve_flow.hpp"
#include "geometry/subject.hpp"
#include "particles/track.hpp"
#include "tree/build_tree.hpp"

namespace lungdose::io {

/// The last stage a command runs.
enum class LastStage { Subject, Tree, Flow, Particles, All };

struct RunInfo {
  std::string out_dir = "lungdose-out";
  int threads = 0;       ///< OpenMP threads used (recorded)
  bool quiet = false;    ///< no terminal summary
  std::string command;   ///< "run", "subject", ...
  /// Split the particles of the case across MPI ranks (false: this rank runs the whole case alone,
  /// as a study does with its cases).
  bool split_particles = true;
  /// Write the output files (false: compute and return the manifest only, e.g. from Python).
  bool write_files = true;
};

/// What the stages computed, for callers that keep the objects (the Python module).
struct RunResults {
  geometry::Subject subject;
  tree::AirwayTree tree;
  tree::TreeStats tree_stats;
  flow::FlowOptions flow_options;  ///< cfg.flow with the data of its files loaded (flow::load_flow_files)
  flow::FlowSolution flow;
  flow::FlowReport flow_report;
  particles::Outcomes outcomes;
  particles::TrackReport track_report;
  analysis::DepositionReport deposition;
};

/// The seeding windows of the breathing manoeuvre, one per inhalation, with what the mouth-throat
/// filter needs (mean inspiratory flow, tidal volume). InputError when the pattern has no inhalation.
std::vector<aerosol::BreathForFilter> inhalation_breaths(const flow::FlowOptions& options);

/// The headline figures of a complete run, from its in-memory results (the study tables and pages use
/// them; nothing is read back from summary.json). Fractions are dimensionless; NaN = undefined.
struct RunFigures {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  struct Side {
    double central = kNaN, peripheral = kNaN;  ///< fractions of that lung's mass on its shells
    double c_to_p = kNaN, nc_to_p = kNaN;
  };
  bool complete = false;  ///< the run reached the analysis stage (the figures below are set)
  double mmad_um = kNaN, gsd = kNaN, tidal_volume_mL = kNaN;  ///< case settings, in the units of their names
  std::uint64_t particles = 0;                                ///< particles inhaled
  /// Mass balance, fractions of the inhaled mass (airways = conducting; deposited = mouth-throat + lungs).
  double mouth_throat = kNaN, airways = kNaN, alveolar = kNaN, lungs = kNaN, deposited = kNaN, exhaled = kNaN,
         airborne = kNaN;
  double cadf = kNaN;
  std::array<double, 5> lobe_deposition{kNaN, kNaN, kNaN, kNaN, kNaN};  ///< RUL..LLL, fractions of the lung dose
  std::array<double, 5> lobe_volume{kNaN, kNaN, kNaN, kNaN, kNaN};      ///< RUL..LLL, fractions of the lobes' gas volume
  double right = kNaN, left = kNaN, midline = kNaN;                     ///< fractions of the lung dose
  std::array<Side, 2> central_peripheral{};                             ///< [0] right, [1] left
  bool has_region = false;
  double region_normalised = kNaN, rest_normalised = kNaN;  ///< volume-normalised deposition of the region mask
  double total_time_s = kNaN;
  /// analysis::predicted_fraction() of every analysis::region_names() entry (NaN when undefined).
  std::map<std::string, double> regions;
};

/// Run the stages up to `last`. Returns the manifest (also written to out_dir/summary.json).
/// @param figures  filled (when given) on the rank that holds the outcomes, once the analysis stage has run
/// @param keep     when given and `last` is All, receives every stage's result (moved, not copied) on
///                 the rank that holds the outcomes (rank 0 when the particles are split).
nlohmann::json run_pipeline(const config::CaseConfig& cfg, LastStage last, const RunInfo& info,
                            RunFigures* figures = nullptr, RunResults* keep = nullptr);

// Pieces of the pipeline that a caller running the stages one by one (the Python module) needs, so
// that its results equal run_pipeline's bit for bit.

/// Master seed of the aerosol and transport streams: particles.seed, or run.seed when that is 0.
std::uint64_t particle_seed(const config::CaseConfig& cfg);

/// Stage 4: every inhaled particle of the case, seeded over the inhalations of `flow_options` (the
/// flow options with their files loaded). Throws InputError when the pattern has no inhalation.
aerosol::InhaledParticles inhaled_particles(const config::CaseConfig& cfg, const flow::FlowOptions& flow_options);

/// summary.json "particles" of a tracking run over `ranks` ranks.
nlohmann::json particles_summary(const aerosol::InhaledParticles& inhaled, const particles::TrackReport& report,
                                 int ranks);

/// Stage 6's figures: analysis::analyse_deposition, the mass-balance check and the per-breath deposition
/// (from the flow's breaths; analysis.steady_state_breaths), as run_pipeline computes them.
analysis::DepositionReport deposition_report(const config::CaseConfig& cfg, const geometry::Subject& subject,
                                             const tree::AirwayTree& tree, const flow::FlowSolution& flow,
                                             const particles::Outcomes& outcomes);

/// summary.json's outcome_hash: 16 hex digits of the FNV-1a hash of every outcome array.
std::string outcome_hash_hex(const particles::Outcomes& outcomes);

/// The summary.json sections of the analysis: those of deposition_json (deposition, mass_balance),
/// regions (every regional fraction by its reference-data name, null when undefined) and
/// outcome_hash (outcome_hash_hex).
nlohmann::json analysis_summary(const analysis::DepositionReport& deposition, const particles::Outcomes& outcomes);

}  // namespace lungdose::io
