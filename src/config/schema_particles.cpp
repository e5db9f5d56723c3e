// Case file section [particles]: Lagrangian tracking (DESIGN 3.5; docs/MODEL_particles.md).
#include <fmt/format.h>

#include "config/schema.hpp"
#include "core/units.hpp"

namespace lungdose::config {

using namespace lungdose::units;

namespace {
/// A real key stored in two places (the air is shared by the aerosol and the particle stages).
KeySpec air_key(std::string key, std::string_view unit, double si, double min, double max, double def, std::string doc,
                double aerosol::AirProperties::*field) {
  auto k = real_key(std::move(key), unit, si, min, max, def, std::move(doc),
                    [field](CaseConfig& c) -> double& { return c.particles.air.*field; });
  k.set = [field, si](CaseConfig& c, const Value& v) {
    c.particles.air.*field = std::get<double>(v) * si;
    c.aerosol.air.*field = std::get<double>(v) * si;
  };
  return k;
}
}  // namespace

void add_particles_keys(Schema& s) {
  // --- seeding
  s.keys.push_back(positive_key("particles.seeding_rate_per_s", "1/s", 1.0, 1e8, 250000,
                                "Particles seeded per second of inhalation (the reference cases: 250,000)",
                                [](CaseConfig& c) -> double& { return c.particles.seeding_rate; }));
  s.keys.push_back(int_key("particles.count", 0, 1000000000, 0,
                           "Particles per breath; overrides seeding_rate_per_s x inhalation time when > 0",
                           [](CaseConfig& c, std::int64_t v) { c.particles.count = std::uint64_t(v); }));
  s.keys.push_back(int_key("particles.seed", 0, std::int64_t(1) << 62, 0,
                           "Seed of the particle random streams (sizes, filter, entry points, Brownian motion); 0 = run.seed",
                           [](CaseConfig& c, std::int64_t v) { c.particles.seed = std::uint64_t(v); }));
  s.keys.push_back(choice_key("particles.inlet_profile", {"flux_weighted", "uniform_area"}, "flux_weighted",
                              "Entry points over the tracheal inlet: uniform concentration in the inhaled air (flux-weighted) or uniform over the area (reference model)",
                              [](CaseConfig& c, int i) { c.particles.inlet = particles::InletProfile(i); }));
  // --- models
  s.keys.push_back(choice_key("particles.alveolar_model", {"deposit_on_entry", "acinar_transport"}, "acinar_transport",
                              "Alveolar region: deposit on entering a cluster (reference model) or move with the acinar gas, deposit at a rate, exhale survivors",
                              [](CaseConfig& c, int i) { c.particles.alveolar_model = particles::AlveolarModel(i); }));
  s.keys.push_back(choice_key("particles.bifurcation_model", {"zhang1997", "cai_yu1988", "table", "none"}, "zhang1997",
                              "Carinal impaction of the flow-divider bifurcation transfer: Zhang et al. 1997, Cai & Yu 1988, a tabulated surrogate (CSV), or none",
                              [](CaseConfig& c, int i) { c.particles.bifurcation_model = particles::BifurcationModel(i); }));
  s.keys.push_back(string_key("particles.bifurcation_table", "",
                              "Impaction table for bifurcation_model = \"table\": CSV with columns stokes, angle_deg, probability on a full grid; relative to the case file",
                              [](CaseConfig& c) -> std::string& { return c.particles.bifurcation_table_file; }));
  s.checks.push_back({"particles.bifurcation_table", [](const CaseConfig& c, std::vector<std::string>& p) {
                        if (c.particles.bifurcation_model == particles::BifurcationModel::Table &&
                            c.particles.bifurcation_table_file.empty() && c.particles.bifurcation_table.empty())
                          p.push_back("particles.bifurcation_table = \"\": required when particles.bifurcation_model = \"table\" (a CSV file)");
                      }});
  // --- physics
  s.keys.push_back(bool_key("particles.gravity", true, "Sedimentation: gravity (posture direction) with buoyancy",
                            [](CaseConfig& c) -> bool& { return c.particles.gravity; }));
  s.keys.push_back(bool_key("particles.brownian", true, "Brownian motion of particles up to brownian_max_diameter_um",
                            [](CaseConfig& c) -> bool& { return c.particles.brownian; }));
  s.keys.push_back(real_key("particles.brownian_max_diameter_um", "um", kMicrometre, 0, 100, 1.0,
                            "Largest geometric diameter with Brownian motion (DESIGN 3.5: sub-micron particles)",
                            [](CaseConfig& c) -> double& { return c.particles.brownian_max_diameter; }));
  s.keys.push_back(bool_key("particles.reynolds_correction", true, "Schiller-Naumann drag correction for Re_p > 0.1",
                            [](CaseConfig& c) -> bool& { return c.particles.reynolds_correction; }));
  s.keys.push_back(bool_key("particles.interception", true, "Wall contact when the particle's surface touches the wall (r >= R - d/2)",
                            [](CaseConfig& c) -> bool& { return c.particles.interception; }));
  s.keys.push_back(bool_key("particles.deposition", true, "false: tracer mode, nothing deposits (walls reflect), for checks",
                            [](CaseConfig& c) -> bool& { return c.particles.deposition; }));
  // Air of the reference model (Grill et al.; data/reference/particle_constants.csv, mechanics.csv).
  s.keys.push_back(air_key("particles.air_viscosity_Pa_s", "Pa s", 1.0, 1e-6, 1e-3, 1.79e-5,
                           "Dynamic viscosity of air (reference model: 1.79e-5)", &aerosol::AirProperties::viscosity));
  s.keys.push_back(air_key("particles.air_density_kg_per_m3", "kg/m3", 1.0, 0, 100, 1.18,
                           "Air density (buoyancy, particle Reynolds number; reference model: 1.18)", &aerosol::AirProperties::density));
  s.keys.push_back(air_key("particles.air_mean_free_path_um", "um", kMicrometre, 0, 10, 0.0665,
                           "Mean free path of air for the Cunningham slip correction (Hinds 1999: 0.0665)",
                           &aerosol::AirProperties::mean_free_path));
  s.keys.push_back(air_key("particles.temperature_K", "K", 1.0, 200, 400, 310.15,
                           "Air temperature for Brownian motion (37 degC)", &aerosol::AirProperties::temperature));
  // --- acinus (Haefeli-Bleuer & Weibel 1988; Ochs et al. 2004; data/reference/mechanics.csv)
  s.keys.push_back(real_key("particles.acinus.reference_volume_mm3", "mm3", kCubicMillimetre, 1, 10000, 187,
                            "Volume of the acinus whose geometry is given below (Haefeli-Bleuer & Weibel 1988: 187)",
                            [](CaseConfig& c) -> double& { return c.particles.acinus.reference_volume; }));
  s.keys.push_back(int_key("particles.acinus.generations", 1, 20, 9,
                           "Alveolated duct generations along the acinar path (Haefeli-Bleuer & Weibel 1988: 9, range 6-12)",
                           [](CaseConfig& c, std::int64_t v) { c.particles.acinus.generations = int(v); }));
  s.keys.push_back(real_key("particles.acinus.path_length_mm", "mm", kMillimetre, 0.5, 50, 8.8,
                            "Acinar path length, entrance to end (Haefeli-Bleuer & Weibel 1988: 8.8)",
                            [](CaseConfig& c) -> double& { return c.particles.acinus.path_length; }));
  s.keys.push_back(real_key("particles.acinus.duct_diameter_entry_mm", "mm", kMillimetre, 0.05, 5, 0.5,
                            "Duct lumen diameter at the acinar entrance (Haefeli-Bleuer & Weibel 1988: 0.5)",
                            [](CaseConfig& c) -> double& { return c.particles.acinus.duct_diameter_entry; }));
  s.keys.push_back(real_key("particles.acinus.duct_diameter_end_mm", "mm", kMillimetre, 0.05, 5, 0.27,
                            "Duct lumen diameter at the last acinar generation (Haefeli-Bleuer & Weibel 1988: 0.27)",
                            [](CaseConfig& c) -> double& { return c.particles.acinus.duct_diameter_end; }));
  s.keys.push_back(real_key("particles.acinus.alveolus_volume_um3", "um3", 1e-18, 1e5, 1e8, 4.2e6,
                            "Mean alveolar volume (Ochs et al. 2004: 4.2e6)",
                            [](CaseConfig& c) -> double& { return c.particles.acinus.alveolus_volume; }));
  s.keys.push_back(bool_key("particles.acinus.deposition", true, "Deposition by sedimentation and diffusion in the acinus",
                            [](CaseConfig& c) -> bool& { return c.particles.acinus.deposition; }));
  // --- integration
  s.keys.push_back(choice_key("particles.integrator", {"exponential", "forward_euler"}, "exponential",
                              "Time integrator: exact exponential update (stable for any step) or forward Euler (reference, small steps)",
                              [](CaseConfig& c, int i) { c.particles.integrator = particles::Integrator(i); }));
  s.keys.push_back(real_key("particles.euler_step_us", "us", 1e-6, 1e-3, 1e4, 1.0,
                            "Fixed step of the forward Euler reference (stable below 2 tau; tau = 3.6 us at 1 um)",
                            [](CaseConfig& c) -> double& { return c.particles.euler_step; }));
  s.keys.push_back(real_key("particles.max_radial_step", "", 1.0, 0.01, 2, 0.5,
                            "Largest transverse displacement per step, as a fraction of the airway radius",
                            [](CaseConfig& c) -> double& { return c.particles.max_radial_step; }));
  s.keys.push_back(real_key("particles.max_brownian_step", "", 1.0, 0.001, 1, 0.1,
                            "Largest Brownian rms displacement per step, as a fraction of the airway radius",
                            [](CaseConfig& c) -> double& { return c.particles.max_brownian_step; }));
  s.keys.push_back(real_key("particles.flow_change_tolerance", "", 1.0, 0.001, 1, 0.05,
                            "Largest change of the tracheal flow within one step, as a fraction of its peak",
                            [](CaseConfig& c) -> double& { return c.particles.flow_change_tolerance; }));
  s.keys.push_back(real_key("particles.max_step_s", "s", 1.0, 1e-6, 100, 1.0, "Largest time step",
                            [](CaseConfig& c) -> double& { return c.particles.max_step; }));
  s.keys.push_back(int_key("particles.max_steps", 1, 1000000000000, 2000000,
                           "Safety cap on steps per particle (a particle exceeding it is left airborne and counted)",
                           [](CaseConfig& c, std::int64_t v) { c.particles.max_steps_per_particle = std::uint64_t(v); }));
  // --- output
  s.keys.push_back(int_key("particles.trajectory_count", 0, 100000, 0,
                           "Particles (evenly spaced ids) whose trajectories are recorded for movies; 0 = none",
                           [](CaseConfig& c, std::int64_t v) { c.particles.trajectory_count = std::uint64_t(v); }));
}

}  // namespace lungdose::config
