// Centreline graph -> central airways (central_airways_from_graph): degree-2 chains merge into straight
// airways with the median radius of their interior points, noisy radii are lowered to the parent's with
// a count, and cycles, separate parts and gross radius violations stop with an InputError naming the source.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/units.hpp"
#include "tree/central_airways.hpp"
#include "tree/centreline_graph.hpp"

using namespace lungdose;
using namespace lungdose::tree;
using lungdose::units::kMillimetre;

namespace {

/// Appends a polyline from point `from` to `to` (new interior points with the given radii) to g and
/// returns the index of the end point (a new point unless `end` >= 0).
std::int32_t add_chain(CentrelineGraph& g, std::int32_t from, const Vec3& to, const std::vector<double>& interior_radii,
                       double end_radius, std::int32_t end = -1) {
  const Vec3 a = g.point[from];
  const int n = int(interior_radii.size()) + 1;
  std::int32_t prev = from;
  for (int k = 1; k < n; ++k) {
    g.point.push_back(a + (to - a) * (double(k) / n) + Vec3{0.3e-3 * (k % 2), 0, 0});  // a wiggly centreline
    g.radius.push_back(interior_radii[k - 1]);
    const std::int32_t cur = std::int32_t(g.point.size() - 1);
    g.segment.push_back({prev, cur});
    prev = cur;
  }
  if (end < 0) {
    g.point.push_back(to);
    g.radius.push_back(end_radius);
    end = std::int32_t(g.point.size() - 1);
  }
  g.segment.push_back({prev, end});
  return end;
}

/// A trachea and two main bronchi as noisy polylines (mm radii), in metres.
CentrelineGraph y_tree(double right_scale = 1.0) {
  CentrelineGraph g;
  g.source = "y.json";
  g.point.push_back({0, 0, 0.2});
  g.radius.push_back(8.5e-3);
  const auto mm = [](std::vector<double> v) {
    for (auto& x : v) x *= kMillimetre;
    return v;
  };
  const std::int32_t carina = add_chain(g, 0, {0, 0, 0.1}, mm({9.1, 8.8, 9.0, 12.0, 9.2}), 11e-3);
  add_chain(g, carina, {-0.03, 0, 0.08}, mm({7.0 * right_scale, 6.9 * right_scale, 7.3 * right_scale}), 3e-3);
  add_chain(g, carina, {0.045, 0, 0.07}, mm({6.0, 6.2, 5.9, 30.0}), 2e-3);
  return g;
}

std::string error_of(const CentrelineGraph& g, double gross = 1.5) {
  try {
    central_airways_from_graph(g, gross);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CentrelineGraph, ChainsMergeIntoStraightAirwaysWithTheMedianRadiusOfTheirPoints) {
  const auto g = y_tree();
  CentrelineImportReport rep;
  const auto ca = central_airways_from_graph(g, 1.5, &rep);
  ASSERT_EQ(ca.airway_count(), 3);
  EXPECT_EQ(rep.points, std::int32_t(g.point.size()));
  EXPECT_EQ(rep.segments, std::int32_t(g.segment.size()));
  EXPECT_EQ(rep.airways, 3);
  EXPECT_EQ(rep.radii_adjusted, 0);
  EXPECT_EQ(ca.parent, (std::vector<std::int32_t>{-1, 0, 0}));
  // Airway 0 runs from the root to the carina, straight (its wiggly interior points are dropped).
  EXPECT_EQ(ca.node_position.size(), 4u);
  EXPECT_LT(norm(ca.node_position[ca.proximal_node[0]] - Vec3{0, 0, 0.2}), 1e-15);
  EXPECT_LT(norm(ca.node_position[ca.distal_node[0]] - Vec3{0, 0, 0.1}), 1e-15);
  EXPECT_EQ(ca.proximal_node[1], ca.distal_node[0]);
  EXPECT_EQ(ca.proximal_node[2], ca.distal_node[0]);
  // Medians of the interior points: {9.1, 8.8, 9.0, 12.0, 9.2} -> 9.1 (the outlier 12 and the ends are
  // ignored); {7.0, 6.9, 7.3} -> 7.0; {6.0, 6.2, 5.9, 30.0} -> (6.0 + 6.2) / 2 = 6.1.
  EXPECT_NEAR(ca.radius[0], 9.1e-3, 1e-15);
  EXPECT_NEAR(ca.radius[1] + ca.radius[2], 13.1e-3, 1e-15);
  EXPECT_NEAR(std::max(ca.radius[1], ca.radius[2]), 7.0e-3, 1e-15);
  EXPECT_EQ(ca.name.size(), 3u);
  // Every segment belongs to the airway of its chain.
  ASSERT_EQ(rep.segment_airway.size(), g.segment.size());
  for (std::size_t s = 0; s < 6; ++s) EXPECT_EQ(rep.segment_airway[s], 0) << s;
  for (std::size_t s = 6; s < g.segment.size(); ++s) EXPECT_GE(rep.segment_airway[s], 1) << s;
}

TEST(CentrelineGraph, ASingleSegmentAirwayTakesTheMeanOfItsEnds) {
  CentrelineGraph g;
  g.source = "two_points";
  g.point = {{0, 0, 0.1}, {0, 0, 0}};
  g.radius = {9e-3, 7e-3};
  g.segment = {{1, 0}};
  const auto ca = central_airways_from_graph(g);
  ASSERT_EQ(ca.airway_count(), 1);
  EXPECT_NEAR(ca.radius[0], 8e-3, 1e-15);
  EXPECT_EQ(ca.node_position[ca.proximal_node[0]].z, 0.1) << "root: the wider end";
}

TEST(CentrelineGraph, NoisyRadiiAreLoweredToTheParentAndCounted) {
  // The right main bronchus's median 7.0 x 1.35 = 9.45 mm exceeds the trachea's 9.1 mm (ratio 1.038):
  // measurement noise, lowered to 9.1 mm and counted once.
  const auto g = y_tree(1.35);
  CentrelineImportReport rep;
  const auto ca = central_airways_from_graph(g, 1.5, &rep);
  EXPECT_EQ(rep.radii_adjusted, 1);
  EXPECT_NEAR(rep.largest_child_ratio, 7.0 * 1.35 / 9.1, 1e-12);
  EXPECT_NEAR(std::max(ca.radius[1], ca.radius[2]), ca.radius[0], 1e-15);
  for (std::int32_t a = 1; a < ca.airway_count(); ++a) EXPECT_LE(ca.radius[a], ca.radius[ca.parent[a]]);
  // With a stricter limit the same excess is a gross violation naming the airway.
  const auto e = error_of(g, 1.02);
  EXPECT_NE(e.find("y.json"), std::string::npos) << e;
  EXPECT_NE(e.find("airway 1"), std::string::npos) << e;
  EXPECT_NE(e.find("1.04 x that of its parent airway 0"), std::string::npos) << e;
}

TEST(CentrelineGraph, AChildMoreThanOneAndAHalfTimesItsParentIsAnError) {
  const auto g = y_tree(2.0);  // 14 mm under a 9.1 mm trachea: 1.54 x
  const auto e = error_of(g);
  EXPECT_NE(e.find("y.json"), std::string::npos) << e;
  EXPECT_NE(e.find("1.54 x that of its parent"), std::string::npos) << e;
  EXPECT_EQ(error_of(y_tree(1.6)), "") << "1.23 x: lowered, not an error";
}

TEST(CentrelineGraph, ACycleIsAnError) {
  auto g = y_tree();
  // Join the two bronchial ends: a loop through the carina.
  g.segment.push_back({std::int32_t(g.point.size() - 1), 10});
  const auto e = error_of(g);
  EXPECT_NE(e.find("y.json"), std::string::npos) << e;
  EXPECT_NE(e.find("closes a cycle"), std::string::npos) << e;
  // A ring with no open end at all.
  CentrelineGraph r;
  r.source = "ring.vtp";
  r.point = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}};
  r.radius = {1e-3, 1e-3, 1e-3};
  r.segment = {{0, 1}, {1, 2}, {2, 0}};
  const auto e2 = error_of(r);
  EXPECT_NE(e2.find("ring.vtp"), std::string::npos) << e2;
  EXPECT_NE(e2.find("cycle"), std::string::npos) << e2;
}

TEST(CentrelineGraph, TwoRootsOrSeparatePartsAreAnError) {
  auto g = y_tree();
  // A second, smaller tree beside the first: two roots.
  const std::int32_t n = std::int32_t(g.point.size());
  g.point.push_back({0.2, 0, 0.2});
  g.radius.push_back(5e-3);
  add_chain(g, n, {0.2, 0, 0.1}, {4e-3, 4e-3}, 3e-3);
  const auto e = error_of(g);
  EXPECT_NE(e.find("y.json"), std::string::npos) << e;
  EXPECT_NE(e.find("2 separate parts"), std::string::npos) << e;
  EXPECT_NE(e.find("two roots"), std::string::npos) << e;
  // A point on no segment is a part of its own.
  auto h = y_tree();
  h.point.push_back({0.3, 0, 0});
  h.radius.push_back(1e-3);
  EXPECT_NE(error_of(h).find("2 separate parts"), std::string::npos);
}

TEST(CentrelineGraph, TheRootIsTheWidestEndOrTheGivenOne) {
  auto g = y_tree();
  g.root = 0;
  auto ca = central_airways_from_graph(g);
  EXPECT_EQ(ca.node_position[ca.proximal_node[0]].z, 0.2);
  // A given root must be an open end.
  g.root = 1;
  const auto e = error_of(g);
  EXPECT_NE(e.find("the root, point 1"), std::string::npos) << e;
  // Equal end radii: the most superior end wins.
  CentrelineGraph s;
  s.source = "tie";
  s.point = {{0, 0, 0}, {0, 0, 0.05}, {0, 0, 0.1}};
  s.radius = {2e-3, 2e-3, 2e-3};
  s.segment = {{0, 1}, {1, 2}};
  ca = central_airways_from_graph(s);
  EXPECT_EQ(ca.node_position[ca.proximal_node[0]].z, 0.1);
}

TEST(CentrelineGraph, BadPointsAndSegmentsNameTheSource) {
  auto g = y_tree();
  g.radius[3] = 0;
  EXPECT_NE(error_of(g).find("y.json: point 3"), std::string::npos) << error_of(g);
  g = y_tree();
  g.point[2] = g.point[1];
  EXPECT_NE(error_of(g).find("zero length"), std::string::npos) << error_of(g);
  g = y_tree();
  g.segment.clear();
  EXPECT_NE(error_of(g).find("no centreline segments"), std::string::npos) << error_of(g);
}
