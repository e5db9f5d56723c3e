#pragma once
/// The pipeline: runs the stages on a case in order, writes each stage's outputs and the run's
/// manifest summary.json. Used by the CLI (run, subject, ...) and the study runner.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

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

/// Run the stages up to `last`. Returns the manifest (also written to out_dir/summary.json).
/// @param keep  when given and `last` is All, receives every stage's result (moved, not copied) on
///              the rank that holds the outcomes (rank 0 when the particles are split).
nlohmann::json run_pipeline(const config::CaseConfig& cfg, LastStage last, const RunInfo& info,
                            RunResults* keep = nullptr);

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

/// summary.json's outcome_hash: 16 hex digits of the FNV-1a hash of every outcome array.
std::string outcome_hash_hex(const particles::Outcomes& outcomes);

/// The summary.json sections of the analysis: those of deposition_json (deposition, mass_balance),
/// regions (every regional fraction by its reference-data name, null when undefined) and
/// outcome_hash (outcome_hash_hex).
nlohmann::json analysis_summary(const analysis::DepositionReport& deposition, const particles::Outcomes& outcomes);

}  // namespace lungdose::io
