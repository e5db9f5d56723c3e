// Validation of the airflow options: every problem at once, each naming its case key, value and range.
#include "flow/options.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/units.hpp"

namespace lungdose::flow {

using namespace units;

const char* to_string(ResistanceModel m) {
  switch (m) {
    case ResistanceModel::Poiseuille: return "poiseuille";
    case ResistanceModel::Pedley: return "pedley";
    case ResistanceModel::VanErtbruggen: return "van_ertbruggen";
  }
  return "?";
}
const char* to_string(BreathingPatternKind p) {
  switch (p) {
    case BreathingPatternKind::ConstantFlow: return "constant_flow";
    case BreathingPatternKind::Sinusoidal: return "sinusoidal";
    case BreathingPatternKind::Table: return "table";
  }
  return "?";
}
const char* to_string(Drive d) { return d == Drive::Flow ? "flow" : "pressure"; }
const char* to_string(LinearSolver s) { return s == LinearSolver::Tree ? "tree" : "sparse_lu"; }

void FlowOptions::validate() const {
  std::vector<std::string> p;
  // value: SI; factor: SI per unit of the key.
  auto need = [&](bool ok, const char* key, double value, double factor, const char* rule, const char* unit) {
    if (!ok || !std::isfinite(value)) p.push_back(fmt::format("{} = {:g}: must be {} ({})", key, value / factor, rule, unit));
  };
  const auto& b = breathing;
  need(b.tidal_volume > 0, "breathing.tidal_volume_mL", b.tidal_volume, kMillilitre, "> 0", "mL");
  need(b.inhalation_flow > 0, "breathing.inhalation_flow_L_per_min", b.inhalation_flow, kLitrePerMinute, "> 0", "L/min");
  need(b.exhalation_flow > 0, "breathing.exhalation_flow_mL_per_s", b.exhalation_flow, kMillilitrePerSecond, "> 0", "mL/s");
  need(b.ramp >= 0, "breathing.ramp_s", b.ramp, 1, ">= 0", "s");
  need(b.breath_hold >= 0, "breathing.breath_hold_s", b.breath_hold, 1, ">= 0", "s");
  need(b.breaths_per_min > 0, "breathing.breaths_per_min", b.breaths_per_min, 1, "> 0", "1/min");
  need(b.number_of_breaths >= 1, "breathing.number_of_breaths", b.number_of_breaths, 1, ">= 1", "count");
  need(b.muscle_pressure >= 0, "breathing.muscle_pressure_cmH2O", b.muscle_pressure, kCmH2O, ">= 0 (0 = automatic)", "cmH2O");
  if (b.pattern == BreathingPatternKind::Table && b.table_time.empty())
    p.push_back(b.table_file.empty()
                    ? std::string("breathing.table_file = \"\": required when breathing.pattern = \"table\" (a CSV file time_s,flow_mL_per_s)")
                    : fmt::format("breathing.table_file = \"{}\": the table has not been read (io::load_case_tables)", b.table_file));
  if (!mechanics.cluster_field_file.empty() && mechanics.cluster_elastance_factor.empty() && mechanics.cluster_damping_factor.empty())
    p.push_back(fmt::format("flow.cluster_field_file = \"{}\": the file has not been read (io::load_cluster_field)",
                            mechanics.cluster_field_file));
  need(gas.density > 0, "flow.air_density_kg_per_m3", gas.density, 1, "> 0", "kg/m^3");
  need(gas.viscosity > 0, "flow.air_viscosity_Pa_s", gas.viscosity, 1, "> 0", "Pa s");
  const auto& m = mechanics;
  if (m.resistance_model != ResistanceModel::Poiseuille) need(m.pedley_gamma > 0, "flow.pedley_gamma", m.pedley_gamma, 1, "> 0", "-");
  need(m.lung_specific_elastance > 0, "flow.lung_specific_elastance_cmH2O", m.lung_specific_elastance, kCmH2O, "> 0", "cmH2O");
  need(m.chest_wall_specific_elastance >= 0, "flow.chest_wall_specific_elastance_cmH2O", m.chest_wall_specific_elastance, kCmH2O,
       ">= 0", "cmH2O");
  need(m.tissue_damping >= 0, "flow.tissue_damping_cmH2O_s_per_L", m.tissue_damping, kCmH2OSecondPerLitre, ">= 0", "cmH2O s/L");
  need(m.pleural_pressure_frc < 0, "flow.pleural_pressure_frc_cmH2O", m.pleural_pressure_frc, kCmH2O, "< 0", "cmH2O");
  need(m.pleural_pressure_gradient >= 0, "flow.pleural_pressure_gradient_cmH2O_per_cm", m.pleural_pressure_gradient,
       kCmH2OPerCentimetre, ">= 0", "cmH2O/cm");
  need(m.frc > 0, "subject.frc_mL", m.frc, kMillilitre, "> 0", "mL");
  need(m.frc_standing_over_supine >= 1, "flow.frc_standing_over_supine", m.frc_standing_over_supine, 1, ">= 1", "-");
  need(m.total_lung_capacity > m.frc, "flow.total_lung_capacity_mL", m.total_lung_capacity, kMillilitre,
       fmt::format("> subject.frc_mL = {:g}", m.frc / kMillilitre).c_str(), "mL");
  if (m.total_lung_capacity > m.frc && b.pattern != BreathingPatternKind::Table && m.frc + b.tidal_volume > m.total_lung_capacity)
    p.push_back(fmt::format("breathing.tidal_volume_mL = {:g}: FRC ({:g} mL) plus the tidal volume exceeds the total lung capacity "
                            "flow.total_lung_capacity_mL = {:g} mL",
                            b.tidal_volume / kMillilitre, m.frc / kMillilitre, m.total_lung_capacity / kMillilitre));
  need(m.region_elastance_factor > 0, "flow.region_elastance_factor", m.region_elastance_factor, 1, "> 0", "-");
  need(m.region_damping_factor > 0, "flow.region_damping_factor", m.region_damping_factor, 1, "> 0", "-");
  static constexpr const char* kLobe[5] = {"RUL", "RML", "RLL", "LUL", "LLL"};
  for (int l = 0; l < 5; ++l)
    need(m.lobe_elastance_factor[l] > 0, fmt::format("flow.elastance_factor_{}", kLobe[l]).c_str(), m.lobe_elastance_factor[l], 1,
         "> 0", "-");
  for (std::size_t c = 0; c < m.cluster_elastance_factor.size(); ++c)
    if (!(m.cluster_elastance_factor[c] > 0)) {
      p.push_back(fmt::format("flow.cluster_field_file: E_factor of cluster {} = {:g}: must be > 0", c, m.cluster_elastance_factor[c]));
      break;
    }
  for (std::size_t c = 0; c < m.cluster_damping_factor.size(); ++c)
    if (!(m.cluster_damping_factor[c] > 0)) {
      p.push_back(fmt::format("flow.cluster_field_file: eta_factor of cluster {} = {:g}: must be > 0", c, m.cluster_damping_factor[c]));
      break;
    }
  const auto& s = solver;
  need(s.time_step >= 1e-3 * kMillisecond, "flow.time_step_ms", s.time_step, kMillisecond, ">= 0.001", "ms");
  need(s.output_every >= 1, "flow.output_every", s.output_every, 1, ">= 1", "steps");
  need(s.newton_tolerance > 0, "flow.newton_tolerance_Pa", s.newton_tolerance, 1, "> 0", "Pa");
  need(s.newton_max_iterations >= 1, "flow.newton_max_iterations", s.newton_max_iterations, 1, ">= 1", "count");
  if (!p.empty()) {
    std::string msg = p.size() == 1 ? "invalid flow options:" : fmt::format("invalid flow options ({} problems):", p.size());
    for (const auto& x : p) msg += "\n  " + x;
    throw InputError(msg);
  }
}

}  // namespace lungdose::flow
