#pragma once
/// Mechanics of the lung and chest wall, calibrated from the subject (docs/MODEL.md section 3).
///
/// Alveolar cluster c (Kelvin-Voigt; Roth et al. 2017, 4C reduced_lung terminal unit):
///     p_alv,c - p_pl,c = E_c (V_c / V0_c - 1) + eta_c Q_c / V0_c,   dV_c/dt = Q_c,
/// E_c = E_s f_c with the specific lung elastance E_s = 13.8 cmH2O (Chiumello et al. 2008) and the
/// product f_c of the region, lobe and field-file factors.
/// Damping: the lumped tissue damping B (32.9 cmH2O s/L) is distributed with one viscosity
/// eta = B sum_c V0_c for every cluster. A cluster's viscous resistance is eta / V0_c, so the parallel
/// combination over all clusters is 1 / sum_c (V0_c / eta) = B exactly, and every healthy cluster has
/// the same Kelvin-Voigt time constant eta / E_s (about 6 s with the defaults; see the report).
/// Pleural pressure at cluster c: p_pl,c = P + G (g_hat . (x_c - x_ref)), G = 0.25 cmH2O/cm scaled by
/// |g| / g0, g_hat the unit gravity vector (dependent regions have the higher, less negative pressure),
/// x_ref the volume centroid of the clusters. Chest wall (passive, specific to the lung's stress-free
/// volume like the lung, so that lung/total elastance = 13.8 / (13.8 + 5.7) = 0.71 as in Chiumello):
///     P = E_cw (V_lung - V0_cw) / V0_L + p_posture - p_mus.
///
/// Single-compartment surrogate (the calibration):
///     FRC_posture = FRC_standing (upright) or FRC_standing / 1.4 (supine; Ibanez & Raurich 1982),
///     lung balance at FRC (p_alv = 0, P = p_pl,FRC):   V0_L = FRC_posture / (1 - p_pl,FRC / E_s),
///     chest wall calibrated standing:                    V0_cw = FRC_standing - p_pl,FRC V0_L / E_cw,
///     posture offset so that P(FRC_posture) = p_pl,FRC:  p_posture = p_pl,FRC - E_cw (FRC_posture - V0_cw) / V0_L
/// (0 upright; about +3 cmH2O supine: the abdomen loads the diaphragm). The imaged cluster volumes set
/// the shape: V0_c = k V_img,c with k chosen so that the clusters in static balance at FRC,
/// V_c(0) = V0_c (1 - p_pl,c / E_c), sum exactly to FRC_posture.
/// Posture comes from the subject's gravity vector: vertical (|g_z| largest) = upright, horizontal =
/// supine (the FRC factor applies to any horizontal posture); |g| = 0 removes the hydrostatic gradient.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec3.hpp"
#include "flow/options.hpp"
#include "geometry/options.hpp"
#include "geometry/subject.hpp"
#include "tree/airway_tree.hpp"

namespace lungdose::flow {

/// The calibrated single-compartment values and checks, reported in flow_summary.json.
struct Calibration {
  geometry::Posture posture = geometry::Posture::Upright;
  double gravity = 0;                   ///< |g| [m/s^2]
  Vec3 down;                            ///< unit vector along gravity (0 when weightless)
  Vec3 reference_point;                 ///< hydrostatic reference x_ref (cluster volume centroid) [m]
  double hydrostatic_gradient = 0;      ///< G [Pa/m] (scaled by |g| / g0)
  double imaged_volume = 0;             ///< V_img = sum of cluster volumes [m^3]
  double frc_standing = 0;              ///< [m^3]
  double frc = 0;                       ///< FRC in the posture [m^3]
  double pleural_pressure_frc = 0;      ///< [Pa]
  double lung_stress_free_volume = 0;   ///< V0_L of the surrogate [m^3]
  double chest_wall_stress_free_volume = 0;  ///< V0_cw [m^3]
  double chest_wall_elastance = 0;      ///< E_cw / V0_L [Pa/m^3]
  double posture_pressure_offset = 0;   ///< p_posture [Pa]
  double cluster_volume_scale = 0;      ///< k in V0_c = k V_img,c [-]
  double cluster_stress_free_volume = 0;///< sum_c V0_c [m^3]
  double tissue_viscosity = 0;          ///< eta [Pa s]
  double tissue_time_constant = 0;      ///< eta / E_s [s]
  double lung_compliance = 0;           ///< sum_c V0_c / E_c [m^3/Pa]
  double chest_wall_compliance = 0;     ///< V0_L / E_cw [m^3/Pa] (infinite when E_cw = 0)
  double respiratory_compliance = 0;    ///< series combination [m^3/Pa]
  double frc_strain_min = 0, frc_strain_max = 0, frc_strain_mean = 0;  ///< V(0)/V0 - 1 over clusters [-]
  std::int32_t clusters_below_stress_free = 0;  ///< clusters with V(0) < V0 (compressed at FRC)
  double image_minus_frc = 0;           ///< V_img - FRC_posture [m^3] (about half a tidal volume for a mean tidal CT)
};

/// Per-cluster mechanics (SoA, cluster ids as in the tree).
struct ClusterMechanics {
  std::vector<double> stress_free_volume;  ///< V0_c [m^3]
  std::vector<double> elastance;           ///< E_c [Pa] (specific)
  std::vector<double> viscosity;           ///< eta_c [Pa s]
  std::vector<double> pleural_offset;      ///< p_pl,c - P [Pa] (hydrostatic)
  std::vector<double> frc_volume;          ///< V_c at FRC in static balance [m^3]
};

/// Posture of a gravity vector (see the header comment).
geometry::Posture posture_of(const Vec3& gravity);

/// Calibrate the mechanics. Throws InputError when the options and the tree are inconsistent (field
/// vectors of the wrong size, a cluster with no gas at FRC).
Calibration calibrate(const tree::AirwayTree& tree, const geometry::Subject& subject, const MechanicsOptions& options,
                      ClusterMechanics* clusters = nullptr);

}  // namespace lungdose::flow
