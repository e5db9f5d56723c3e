// Calibration of lung and chest-wall mechanics (single-compartment surrogate) and the distribution of
// the lumped tissue damping. Reference values: data/reference/mechanics.csv.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/units.hpp"
#include "flow/calibration.hpp"
#include "test_trees.hpp"

using namespace lungdose::flow;
using namespace lungdose::units;
using lungdose::geometry::Posture;

TEST(Calibration, ClustersAreInStaticBalanceAtFrc) {
  const auto tree = flowtest::weibel_tree(8);
  const MechanicsOptions o;
  ClusterMechanics m;
  const auto cal = calibrate(tree, flowtest::upright(), o, &m);
  EXPECT_EQ(cal.posture, Posture::Upright);
  double v = 0;
  for (int c = 0; c < tree.cluster_count(); ++c) {
    v += m.frc_volume[c];
    // Alveolar pressure 0 at rest: E (V/V0 - 1) = -(p_pl,FRC + h_c).
    EXPECT_NEAR(m.elastance[c] * (m.frc_volume[c] / m.stress_free_volume[c] - 1), -(o.pleural_pressure_frc + m.pleural_offset[c]),
                1e-9);
  }
  EXPECT_NEAR(v, 3.3e-3, 1e-15);  // sum of the clusters at FRC = FRC
  // Chest wall at FRC gives the pleural pressure at FRC.
  EXPECT_NEAR(cal.chest_wall_elastance * (cal.frc - cal.chest_wall_stress_free_volume) + cal.posture_pressure_offset,
              o.pleural_pressure_frc, 1e-9);
  EXPECT_NEAR(cal.posture_pressure_offset, 0.0, 1e-9);  // upright: no offset
  // V0_L = FRC / (1 + 4.11 / 13.8) = 2.543 L.
  EXPECT_NEAR(cal.lung_stress_free_volume, 3.3e-3 / (1 + 4.11 / 13.8), 1e-12);
  EXPECT_NEAR(cal.cluster_stress_free_volume, cal.lung_stress_free_volume, 1e-12);  // uniform elastance
  EXPECT_NEAR(cal.image_minus_frc, 0.2e-3, 1e-12);  // 3.5 L imaged = FRC + 200 mL
}

TEST(Calibration, SupineFrcIsStandingOverFactorWithAPleuralOffset) {
  const auto tree = flowtest::weibel_tree(6);
  const MechanicsOptions o;  // FRC 3.3 L standing, factor 1.4
  const auto cal = calibrate(tree, flowtest::supine(), o);
  EXPECT_EQ(cal.posture, Posture::Supine);
  EXPECT_NEAR(cal.frc, 3.3e-3 / 1.4, 1e-15);
  // Offset = E_cw (FRC_standing - FRC_supine) / V0_L: the abdomen raises the pleural pressure (~ +3 cmH2O).
  const double expect = o.chest_wall_specific_elastance * (3.3e-3 - 3.3e-3 / 1.4) / cal.lung_stress_free_volume;
  EXPECT_NEAR(cal.posture_pressure_offset, expect, 1e-9);
  EXPECT_NEAR(cal.posture_pressure_offset / kCmH2O, 2.96, 0.01);
  EXPECT_NEAR(cal.chest_wall_elastance * (cal.frc - cal.chest_wall_stress_free_volume) + cal.posture_pressure_offset,
              o.pleural_pressure_frc, 1e-9);
}

TEST(Calibration, DampingParallelCombinationEqualsLumpedValue) {
  const auto tree = flowtest::random_tree(300);
  const MechanicsOptions o;
  ClusterMechanics m;
  const auto cal = calibrate(tree, flowtest::upright(), o, &m);
  double conductance = 0;  // sum of 1 / (eta_c / V0_c)
  for (int c = 0; c < tree.cluster_count(); ++c) conductance += m.stress_free_volume[c] / m.viscosity[c];
  EXPECT_NEAR(1.0 / conductance, o.tissue_damping, 1e-9 * o.tissue_damping);
  // Default lumped damping 2 cmH2O s/L (the reference model's 32.9 gives eta/E_s = 6.06 s, far above
  // healthy passive time constants; see the flow.tissue_damping_cmH2O_s_per_L key in flow/options.cpp).
  EXPECT_NEAR(o.tissue_damping / kCmH2OSecondPerLitre, 2.0, 1e-12);
  // Kelvin-Voigt time constant eta / E_s = B V0_L / E_s = 2 * 2.543 / 13.8 = 0.37 s for every cluster.
  EXPECT_NEAR(cal.tissue_time_constant, 2.0 * (3.3 / (1 + 4.11 / 13.8)) / 13.8, 1e-9);
  // With the reference model's value the same relation holds (6.06 s).
  MechanicsOptions ref;
  ref.tissue_damping = 32.9 * kCmH2OSecondPerLitre;
  EXPECT_NEAR(calibrate(tree, flowtest::upright(), ref).tissue_time_constant, 32.9 * (3.3 / (1 + 4.11 / 13.8)) / 13.8, 1e-9);
}

TEST(Calibration, RespiratoryComplianceNearNaimarkAndCherniack) {
  // mechanics.csv: respiratory system 0.119 L/cmH2O, chest wall 0.224 L/cmH2O (Naimark & Cherniack 1960).
  // Model: C_L = V0_L / E_s, C_cw = V0_L / E_cw; upright, FRC 3.3 L: 0.184, 0.446 -> 0.130 L/cmH2O.
  // Tolerance: the 0.08-0.15 L/cmH2O and 15 % of 0.119.
  const auto tree = flowtest::weibel_tree(10);
  const auto cal = calibrate(tree, flowtest::upright(), MechanicsOptions{});
  const double crs = cal.respiratory_compliance / kLitrePerCmH2O;
  EXPECT_NEAR(crs, 0.1304, 5e-4);
  EXPECT_GT(crs, 0.08);
  EXPECT_LT(crs, 0.15);
  EXPECT_NEAR(crs, 0.119, 0.15 * 0.119);
  EXPECT_NEAR(cal.lung_compliance / kLitrePerCmH2O, 0.1843, 5e-4);
  EXPECT_NEAR(cal.chest_wall_compliance / kLitrePerCmH2O, 0.4461, 5e-4);
  // Lung / total elastance = 13.8 / (13.8 + 5.7) = 0.71 (Chiumello et al. 2008).
  EXPECT_NEAR(cal.respiratory_compliance / cal.lung_compliance, 13.8 / 19.5, 1e-9);
  // Supine (FRC / 1.4): 0.093 L/cmH2O, still in range.
  const auto sup = calibrate(tree, flowtest::supine(), MechanicsOptions{});
  EXPECT_GT(sup.respiratory_compliance / kLitrePerCmH2O, 0.08);
}

TEST(Calibration, GravityMakesDependentClustersLessInflatedAtFrc) {
  const auto tree = flowtest::weibel_tree(8);
  ClusterMechanics m;
  const auto cal = calibrate(tree, flowtest::upright(), MechanicsOptions{}, &m);
  EXPECT_NEAR(cal.hydrostatic_gradient / kCmH2OPerCentimetre, 0.25, 1e-12);
  int lowest = 0, highest = 0;
  for (int c = 0; c < tree.cluster_count(); ++c) {
    if (tree.cluster_position[c].z < tree.cluster_position[lowest].z) lowest = c;
    if (tree.cluster_position[c].z > tree.cluster_position[highest].z) highest = c;
  }
  // Dependent (low) clusters: less negative pleural pressure, smaller FRC strain.
  EXPECT_GT(m.pleural_offset[lowest], 0);
  EXPECT_LT(m.pleural_offset[highest], 0);
  EXPECT_LT(m.frc_volume[lowest], m.frc_volume[highest]);
  const double dz = tree.cluster_position[highest].z - tree.cluster_position[lowest].z;
  EXPECT_NEAR(m.pleural_offset[lowest] - m.pleural_offset[highest], 0.25 * kCmH2OPerCentimetre * dz, 1e-9);
  // Weightless: no gradient.
  ClusterMechanics w;
  calibrate(tree, flowtest::weightless(), MechanicsOptions{}, &w);
  for (double h : w.pleural_offset) EXPECT_EQ(h, 0.0);
}

TEST(Calibration, RegionLobeAndFieldFactorsScaleElastance) {
  auto tree = flowtest::weibel_tree(5);
  tree.cluster_region[0] = 1;
  MechanicsOptions o;
  o.region_elastance_factor = 3;
  o.lobe_elastance_factor[4] = 2;  // LLL
  o.cluster_elastance_factor.assign(std::size_t(tree.cluster_count()), 1.0);
  o.cluster_damping_factor.assign(std::size_t(tree.cluster_count()), 1.0);
  o.cluster_elastance_factor[2] = 1.5;  // as a cluster field file "2, 1.5, 0.5" sets them (tests/io/test_input_tables.cpp)
  o.cluster_damping_factor[2] = 0.5;
  ClusterMechanics m;
  calibrate(tree, flowtest::weightless(), o, &m);
  const double es = o.lung_specific_elastance;
  for (int c = 0; c < tree.cluster_count(); ++c) {
    double f = (c == 0 ? 3.0 : 1.0) * (tree.cluster_lobe[c] == 5 ? 2.0 : 1.0) * (c == 2 ? 1.5 : 1.0);
    EXPECT_NEAR(m.elastance[c], es * f, 1e-9) << c;
  }
  EXPECT_NEAR(m.viscosity[2], 0.5 * m.viscosity[1], 1e-9 * m.viscosity[1]);
}
