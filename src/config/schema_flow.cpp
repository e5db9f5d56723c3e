// Case file sections [breathing] and [flow] (plus subject.frc_mL): breathing pattern and the airflow
// model (DESIGN 3.3; src/flow/options.hpp). Each key is in the unit its name carries; defaults cite
// their source (data/reference/mechanics.csv and reference_cases.csv).
#include <fmt/format.h>

#include "config/schema.hpp"
#include "core/units.hpp"

namespace lungdose::config {

using namespace lungdose::units;

namespace {
KeySpec below(KeySpec k) {  // make the upper bound exclusive
  k.max_exclusive = true;
  return k;
}
}  // namespace

void add_flow_keys(Schema& s) {
  // --- [breathing] -------------------------------------------------------------------------------
  s.keys.push_back(choice_key("breathing.pattern", {"constant_flow", "sinusoidal", "table"}, "constant_flow",
                              "Breathing manoeuvre: ramped constant flow (reference cases), sinusoidal tidal breathing, or a table of trachea flow",
                              [](CaseConfig& c, int i) { c.flow.breathing.pattern = flow::BreathingPatternKind(i); }));
  s.keys.push_back(choice_key("breathing.drive", {"flow", "pressure"}, "flow",
                              "flow: the trachea flow is prescribed (ventilator or AKITA-type device); pressure: mouth open, muscle pressure follows the pattern's volume curve",
                              [](CaseConfig& c, int i) { c.flow.breathing.drive = flow::Drive(i); }));
  s.keys.push_back(positive_key("breathing.tidal_volume_mL", "mL", kMillilitre, 6000, 600,
                                "Inhaled volume of one breath (reference case 4A: 600 mL; deep cases 1000 mL)",
                                [](CaseConfig& c) -> double& { return c.flow.breathing.tidal_volume; }));
  s.keys.push_back(positive_key("breathing.inhalation_flow_L_per_min", "L/min", kLitrePerMinute, 600, 18,
                                "Plateau flow of the constant-flow inhalation (reference cases: 18 L/min, Conway et al. 2012)",
                                [](CaseConfig& c) -> double& { return c.flow.breathing.inhalation_flow; }));
  s.keys.push_back(positive_key("breathing.exhalation_flow_mL_per_s", "mL/s", kMillilitrePerSecond, 10000, 500,
                                "Plateau flow of the constant-flow exhalation (reference cases: 500 mL/s shallow, 700 mL/s deep)",
                                [](CaseConfig& c) -> double& { return c.flow.breathing.exhalation_flow; }));
  {
    // The same quantity in L/min (the name scripts use); 0 = not given. Applied after the mL/s key.
    KeySpec k = real_key("breathing.exhalation_flow_L_per_min", "L/min", kLitrePerMinute, 0, 600, 0,
                         "Plateau flow of the constant-flow exhalation in L/min; when > 0 it takes precedence over exhalation_flow_mL_per_s",
                         [](CaseConfig& c) -> double& { return c.flow.breathing.exhalation_flow; });
    k.apply = [](CaseConfig& c, const Value& v) {
      if (std::get<double>(v) > 0) c.flow.breathing.exhalation_flow = std::get<double>(v) * kLitrePerMinute;
    };
    s.keys.push_back(std::move(k));
  }
  s.keys.push_back(real_key("breathing.ramp_s", "s", 1.0, 0, 5, 0.4,
                            "Duration of each smooth (raised-cosine) ramp at the start and end of the constant-flow phases (Grill et al.: 0.4 s); "
                            "a phase lasts volume / flow + ramp",
                            [](CaseConfig& c) -> double& { return c.flow.breathing.ramp; }));
  s.keys.push_back(real_key("breathing.breath_hold_s", "s", 1.0, 0, 60, 0,
                            "Breath hold at end-inspiration (the reference cases merge hold and exhalation: 0)",
                            [](CaseConfig& c) -> double& { return c.flow.breathing.breath_hold; }));
  s.keys.push_back(positive_key("breathing.breaths_per_min", "1/min", 1.0, 60, 12,
                                "Breathing rate: period of sinusoidal breaths and of repeated breaths (adult at rest: 12/min, ICRP 66)",
                                [](CaseConfig& c) -> double& { return c.flow.breathing.breaths_per_min; }));
  s.keys.push_back(int_key("breathing.number_of_breaths", 1, 100, 1, "Breaths simulated in a row",
                           [](CaseConfig& c, std::int64_t v) { c.flow.breathing.number_of_breaths = int(v); }));
  s.keys.push_back(real_key("breathing.muscle_pressure_cmH2O", "cmH2O", kCmH2O, 0, 100, 0,
                            "Muscle pressure amplitude for drive = \"pressure\" (0: automatic, the amplitude that inhales breathing.tidal_volume_mL)",
                            [](CaseConfig& c) -> double& { return c.flow.breathing.muscle_pressure; }));
  s.keys.push_back(string_key("breathing.table_file", "",
                              "CSV time_s,flow_mL_per_s (time from 0, strictly increasing; inhalation > 0) for pattern = \"table\"; relative to the case file",
                              [](CaseConfig& c) -> std::string& { return c.flow.breathing.table_file; }));

  // --- subject.frc_mL (used by the flow calibration) -----------------------------------------------
  s.keys.push_back(real_key("subject.frc_mL", "mL", kMillilitre, 500, 8000, 3300,
                            "Standing functional residual capacity (ICRP 66 reference male: 3.3 L); supine FRC = this / flow.frc_standing_over_supine",
                            [](CaseConfig& c) -> double& { return c.flow.mechanics.frc; }));

  // --- [flow] --------------------------------------------------------------------------------------
  s.keys.push_back(choice_key("flow.resistance_model", {"poiseuille", "pedley", "van_ertbruggen"}, "pedley",
                              "Airway resistance: Poiseuille, Pedley et al. 1970 (gamma = flow.pedley_gamma), or van Ertbruggen et al. 2005 gamma by generation",
                              [](CaseConfig& c, int i) { c.flow.mechanics.resistance_model = flow::ResistanceModel(i); }));
  s.keys.push_back(positive_key("flow.pedley_gamma", "", 1.0, 5, 0.327,
                                "Pedley gamma (1.85 / (4 sqrt 2) = 0.327; also van Ertbruggen's value beyond generation 7)",
                                [](CaseConfig& c) -> double& { return c.flow.mechanics.pedley_gamma; }));
  s.keys.push_back(bool_key("flow.inertance", false, "Add the gas inertance rho L / (pi r^2) to every airway",
                            [](CaseConfig& c) -> bool& { return c.flow.mechanics.inertance; }));
  s.keys.push_back(positive_key("flow.air_density_kg_per_m3", "kg/m^3", kKilogramPerCubicMetre, 10, 1.18,
                                "Air density (reference model: 1.18 kg/m^3)",
                                [](CaseConfig& c) -> double& { return c.flow.gas.density; }));
  s.keys.push_back(positive_key("flow.air_viscosity_Pa_s", "Pa s", 1.0, 1e-3, 1.79e-5, "Air dynamic viscosity (reference model: 1.79e-5 Pa s)",
                                [](CaseConfig& c) -> double& { return c.flow.gas.viscosity; }));
  s.keys.push_back(positive_key("flow.lung_specific_elastance_cmH2O", "cmH2O", kCmH2O, 200, 13.8,
                                "Specific lung elastance E_s of every alveolar cluster, p = E_s (V/V0 - 1) (Chiumello et al. 2008)",
                                [](CaseConfig& c) -> double& { return c.flow.mechanics.lung_specific_elastance; }));
  s.keys.push_back(real_key("flow.chest_wall_specific_elastance_cmH2O", "cmH2O", kCmH2O, 0, 200, 5.7,
                            "Specific chest wall elastance, relative to the lung's stress-free volume (lung/total elastance 0.71, Chiumello et al. 2008)",
                            [](CaseConfig& c) -> double& { return c.flow.mechanics.chest_wall_specific_elastance; }));
  // Roth et al. 2017 give 32.9 cmH2O s/L lumped; spread over the clusters that implies a tissue time
  // constant eta/E of ~8 s, far above passive healthy values of 0.3-0.8 s, and it masks regional
  // stiffness. Default: 2 cmH2O s/L (tissue time constant ~0.5 s; tissue resistance of healthy adults
  // is of the order of 1-2 cmH2O s/L at breathing frequencies [check]). Set 32.9 to reproduce the reference model's lumped value.
  s.keys.push_back(real_key("flow.tissue_damping_cmH2O_s_per_L", "cmH2O s/L", kCmH2OSecondPerLitre, 0, 500, 2.0,
                            "Lumped Kelvin-Voigt tissue damping of the lung, shared by the clusters so that their parallel combination equals it (default gives a tissue time constant ~0.5 s; the reference model used 32.9)",
                            [](CaseConfig& c) -> double& { return c.flow.mechanics.tissue_damping; }));
  s.keys.push_back(below(real_key("flow.pleural_pressure_frc_cmH2O", "cmH2O", kCmH2O, -30, 0, -4.11,
                                  "Mean pleural pressure at FRC (Zielinska-Krawczyk et al. 2018)",
                                  [](CaseConfig& c) -> double& { return c.flow.mechanics.pleural_pressure_frc; })));
  s.keys.push_back(real_key("flow.pleural_pressure_gradient_cmH2O_per_cm", "cmH2O/cm", kCmH2OPerCentimetre, 0, 2, 0.25,
                            "Hydrostatic pleural pressure gradient along gravity (0.2-0.3 cmH2O/cm, West); 0 removes gravity from the mechanics",
                            [](CaseConfig& c) -> double& { return c.flow.mechanics.pleural_pressure_gradient; }));
  s.keys.push_back(real_key("flow.frc_standing_over_supine", "", 1.0, 1, 2, 1.4,
                            "Standing / supine FRC ratio (Ibanez & Raurich 1982)",
                            [](CaseConfig& c) -> double& { return c.flow.mechanics.frc_standing_over_supine; }));
  s.keys.push_back(real_key("flow.total_lung_capacity_mL", "mL", kMillilitre, 1000, 12000, 6000,
                            "Total lung capacity: FRC plus the tidal volume must not exceed it (adult male about 6 L)",
                            [](CaseConfig& c) -> double& { return c.flow.mechanics.total_lung_capacity; }));
  s.keys.push_back(positive_key("flow.region_elastance_factor", "", 1.0, 100, 1,
                                "Elastance multiplier of clusters in the region mask (e.g. 2-4 for fibrosis; 1: none)",
                                [](CaseConfig& c) -> double& { return c.flow.mechanics.region_elastance_factor; }));
  s.keys.push_back(positive_key("flow.region_damping_factor", "", 1.0, 100, 1,
                                "Tissue damping multiplier of clusters in the region mask",
                                [](CaseConfig& c) -> double& { return c.flow.mechanics.region_damping_factor; }));
  static constexpr const char* kLobe[5] = {"RUL", "RML", "RLL", "LUL", "LLL"};
  for (int l = 0; l < 5; ++l)
    s.keys.push_back(positive_key(fmt::format("flow.elastance_factor_{}", kLobe[l]), "", 1.0, 100, 1,
                                  fmt::format("Elastance multiplier of every cluster of the {}", kLobe[l]),
                                  [l](CaseConfig& c) -> double& { return c.flow.mechanics.lobe_elastance_factor[l]; }));
  s.keys.push_back(string_key("flow.cluster_field_file", "",
                              "Optional CSV cluster_id,E_factor[,eta_factor] of per-cluster multipliers; relative to the case file",
                              [](CaseConfig& c) -> std::string& { return c.flow.mechanics.cluster_field_file; }));
  s.keys.push_back(real_key("flow.time_step_ms", "ms", kMillisecond, 1e-3, 1000, 5,
                                "Largest backward-Euler time step (phase boundaries are always step ends)",
                                [](CaseConfig& c) -> double& { return c.flow.solver.time_step; }));
  s.keys.push_back(int_key("flow.output_every", 1, 1000, 1,
                           "Store the airway flows and cluster volumes every k-th step (and at every phase boundary)",
                           [](CaseConfig& c, std::int64_t v) { c.flow.solver.output_every = int(v); }));
  s.keys.push_back(positive_key("flow.newton_tolerance_Pa", "Pa", 1.0, 1e3, 1e-7,
                                "Newton stops when every airway's pressure residual is below this",
                                [](CaseConfig& c) -> double& { return c.flow.solver.newton_tolerance; }));
  s.keys.push_back(int_key("flow.newton_max_iterations", 1, 1000, 30, "Newton iterations per time step before the step fails",
                           [](CaseConfig& c, std::int64_t v) { c.flow.solver.newton_max_iterations = int(v); }));
  s.keys.push_back(choice_key("flow.linear_solver", {"tree", "sparse_lu"}, "tree",
                              "Linear solve of each Newton iteration: O(N) tree condensation, or the Eigen SparseLU reference (slow; for checks)",
                              [](CaseConfig& c, int i) { c.flow.solver.linear_solver = flow::LinearSolver(i); }));

  // --- checks across keys ---------------------------------------------------------------------------
  s.checks.push_back({"breathing.table_file", [](const CaseConfig& c, std::vector<std::string>& p) {
                        if (c.flow.breathing.pattern == flow::BreathingPatternKind::Table && c.flow.breathing.table_file.empty())
                          p.push_back("breathing.table_file = \"\": required when breathing.pattern = \"table\" (a CSV file time_s,flow_mL_per_s)");
                      }});
  s.checks.push_back({"breathing.ramp_s", [](const CaseConfig& c, std::vector<std::string>& p) {
                        const auto& b = c.flow.breathing;
                        if (b.pattern != flow::BreathingPatternKind::ConstantFlow) return;
                        if (b.tidal_volume / b.inhalation_flow < b.ramp)
                          p.push_back(fmt::format("breathing.ramp_s = {:g}: the inhalation ramps overlap (tidal volume / inhalation flow = {:.3g} s < "
                                                  "ramp; valid: ramp <= tidal volume / flow, s)",
                                                  b.ramp, b.tidal_volume / b.inhalation_flow));
                        if (b.tidal_volume / b.exhalation_flow < b.ramp)
                          p.push_back(fmt::format("breathing.ramp_s = {:g}: the exhalation ramps overlap (tidal volume / exhalation flow = {:.3g} s < "
                                                  "ramp; valid: ramp <= tidal volume / flow, s)",
                                                  b.ramp, b.tidal_volume / b.exhalation_flow));
                      }});
  s.checks.push_back({"breathing.tidal_volume_mL", [](const CaseConfig& c, std::vector<std::string>& p) {
                        const auto& m = c.flow.mechanics;
                        if (c.flow.breathing.pattern != flow::BreathingPatternKind::Table &&
                            m.frc + c.flow.breathing.tidal_volume > m.total_lung_capacity)
                          p.push_back(fmt::format("breathing.tidal_volume_mL = {:g}: subject.frc_mL ({:g}) plus the tidal volume exceeds "
                                                  "flow.total_lung_capacity_mL = {:g} mL",
                                                  c.flow.breathing.tidal_volume / kMillilitre, m.frc / kMillilitre,
                                                  m.total_lung_capacity / kMillilitre));
                      }});
  s.checks.push_back({"flow.total_lung_capacity_mL", [](const CaseConfig& c, std::vector<std::string>& p) {
                        const auto& m = c.flow.mechanics;
                        if (m.total_lung_capacity <= m.frc)
                          p.push_back(fmt::format("flow.total_lung_capacity_mL = {:g}: must exceed subject.frc_mL = {:g} (mL)",
                                                  m.total_lung_capacity / kMillilitre, m.frc / kMillilitre));
                      }});
  s.checks.push_back({"breathing.breaths_per_min", [](const CaseConfig& c, std::vector<std::string>& p) {
                        const auto& b = c.flow.breathing;
                        if (b.pattern != flow::BreathingPatternKind::ConstantFlow || b.number_of_breaths < 2) return;
                        const double breath = b.tidal_volume / b.inhalation_flow + b.breath_hold + b.tidal_volume / b.exhalation_flow + 2 * b.ramp;
                        if (60.0 / b.breaths_per_min < breath * (1 - 1e-12))
                          p.push_back(fmt::format("breathing.breaths_per_min = {:g}: one breath lasts {:.3g} s, longer than the period 60 / rate "
                                                  "= {:.3g} s (valid: rate <= {:.3g} /min)",
                                                  b.breaths_per_min, breath, 60.0 / b.breaths_per_min, 60.0 / breath));
                      }});
}

}  // namespace lungdose::config
