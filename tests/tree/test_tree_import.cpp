// The central airway template fitted to a subject: a dichotomous tree from the trachea that serves every
// lobe with its Boyden segments. (Centreline files are read in src/io/: tests/io/test_centreline_import.cpp.)
#include <gtest/gtest.h>

#include <array>

#include "test_subject.hpp"
#include "tree/central_airways.hpp"

using namespace lungdose;
using namespace lungdose::tree;
using lungdose::tree::test_support::make_test_subject;

namespace {

const geometry::Subject& subject() {
  static const geometry::Subject s = make_test_subject({3e-3, 0.8, false, false});
  return s;
}

const CentralAirways& template_airways() {
  static const CentralAirways ca = fit_central_airways(subject(), TreeOptions{});
  return ca;
}

}  // namespace

TEST(TreeImport, TemplateIsATreeWithEveryLobeServed) {
  const auto& ca = template_airways();
  ASSERT_GT(ca.airway_count(), 20);
  EXPECT_EQ(ca.parent[0], -1);
  EXPECT_EQ(ca.name[0], "trachea");
  EXPECT_NEAR(ca.radius[0], 9e-3, 1e-12);
  EXPECT_NEAR(norm(ca.node_position[ca.distal_node[0]] - ca.node_position[ca.proximal_node[0]]), 0.12, 1e-12);
  const auto kids = ca.child_counts();
  std::array<int, 5> segments{};
  for (std::int32_t a = 0; a < ca.airway_count(); ++a) {
    if (a > 0) {
      EXPECT_LT(ca.parent[a], a);
      EXPECT_LE(ca.radius[a], ca.radius[ca.parent[a]]);
    }
    EXPECT_LE(kids[a], 2) << "the template is dichotomous";
    if (kids[a] == 0) {
      ASSERT_GE(ca.lobe[a], 1);
      ++segments[ca.lobe[a] - 1];
      EXPECT_EQ(subject().image.label_at(ca.node_position[ca.distal_node[a]]), ca.lobe[a]);
    }
  }
  EXPECT_EQ(segments, (std::array<int, 5>{3, 2, 5, 4, 4})) << "Boyden segments per lobe";
}

