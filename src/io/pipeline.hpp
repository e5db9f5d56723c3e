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
#include "config/case_config.hpp"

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
};

/// The seeding windows of the breathing manoeuvre, one per inhalation, with what the mouth-throat
/// filter needs (mean inspiratory flow, tidal volume). InputError when the pattern has no inhalation.
std::vector<aerosol::BreathForFilter> inhalation_breaths(const flow::FlowOptions& options);

/// The master seed of the particle streams: particles.seed, or run.seed when it is 0.
std::uint64_t particle_seed(const config::CaseConfig& cfg);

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

/// Run the stages up to `last`. Returns the manifest (also written to out_dir/summary.json); fills
/// `figures` (when given) on the rank that writes the files, once the analysis stage has run.
nlohmann::json run_pipeline(const config::CaseConfig& cfg, LastStage last, const RunInfo& info,
                            RunFigures* figures = nullptr);

}  // namespace lungdose::io
