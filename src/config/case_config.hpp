#pragma once
/// The resolved case: one options struct per stage, in SI units, plus provenance (the case as the
/// user wrote it). Built only by load_case(); every value has passed the schema's validation.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "aerosol/options.hpp"
#include "analysis/options.hpp"
#include "flow/options.hpp"
#include "geometry/options.hpp"
#include "particles/options.hpp"
#include "tree/options.hpp"

namespace lungdose::config {

struct RunOptions {
  std::uint64_t seed = 1;     ///< master seed of every random stream
  std::string name;           ///< case name (reports, folder names)
  /// Memory limit of the run [bytes], >= 0; 0 = the default of core/memory.hpp (80 % of the machine's).
  double max_memory = 0;
};

struct CaseConfig {
  RunOptions run;
  geometry::SubjectOptions subject;
  tree::TreeOptions tree;
  flow::FlowOptions flow;
  aerosol::AerosolOptions aerosol;
  particles::ParticleOptions particles;
  analysis::AnalysisOptions analysis;

  std::string source_file;        ///< case file ("" = embedded default)
  nlohmann::json as_written;      ///< every key in the units of its name, after overrides
  nlohmann::json resolved_si;     ///< every key in SI (key names without unit suffix are unchanged)
};

}  // namespace lungdose::config
