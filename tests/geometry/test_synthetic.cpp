// Tests of the built-in synthetic adult lungs (src/geometry/synthetic.hpp, docs/MODEL.md section 1).
// Lobar targets: data/reference/lobar_volume_fractions.csv (Yamada et al. 2020, Respiration 99:598,
// Table 3, supine means, n = 32 healthy adults).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "geometry/lobe.hpp"
#include "geometry/synthetic.hpp"

namespace lungdose::geometry {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Supine mean percentages by region name (RUL..LLL, right_lung, left_lung) from the reference CSV.
std::map<std::string, double> yamada_supine_mean_pct() {
  const std::string path = std::string(LUNGDOSE_REFERENCE_DIR) + "/lobar_volume_fractions.csv";
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::map<std::string, double> out;
  std::string line;
  int column = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (column < 0) {  // header
      column = int(std::find(cells.begin(), cells.end(), "supine_mean_pct") - cells.begin());
      continue;
    }
    if (int(cells.size()) > column) out[cells[0]] = std::stod(cells[std::size_t(column)]);
  }
  return out;
}

/// The defaults of the case keys subject.synthetic.*: 1.75 m, 3.5 L, 2 mm, Yamada 2020 targets.
SyntheticOptions default_options() { return SyntheticOptions{}; }

/// The default image, built once for the tests that only read it.
const LabelImage& default_image() {
  static const LabelImage img = make_synthetic_lungs(default_options());
  return img;
}

struct Census {
  std::array<long long, 6> count{};  // per label 0..5
  long long lung() const { return count[1] + count[2] + count[3] + count[4] + count[5]; }
  double pct(int label) const { return 100.0 * double(count[label]) / double(lung()); }
  double right_pct() const { return 100.0 * double(count[1] + count[2] + count[3]) / double(lung()); }
};

Census census(const LabelImage& img) {
  Census c;
  for (auto l : img.labels) ++c.count[l];
  return c;
}

/// Number of 6-connected components of the voxels with the given label (plain breadth-first search).
int component_count(const LabelImage& img, std::uint8_t label) {
  const auto& g = img.geometry;
  std::vector<char> seen(img.labels.size(), 0);
  std::vector<std::array<int, 3>> queue;
  int components = 0;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const auto v = g.index(i, j, k);
        if (img.labels[v] != label || seen[v]) continue;
        ++components;
        seen[v] = 1;
        queue.assign(1, {i, j, k});
        while (!queue.empty()) {
          const auto p = queue.back();
          queue.pop_back();
          const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
          for (const auto& s : d) {
            const int a = p[0] + s[0], b = p[1] + s[1], c = p[2] + s[2];
            if (!g.inside(a, b, c)) continue;
            const auto w = g.index(a, b, c);
            if (img.labels[w] != label || seen[w]) continue;
            seen[w] = 1;
            queue.push_back({a, b, c});
          }
        }
      }
  return components;
}

/// Centroid [m] of the voxels with a label.
Vec3 centroid(const LabelImage& img, std::uint8_t label) {
  const auto& g = img.geometry;
  Vec3 sum;
  long long n = 0;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i)
        if (img.labels[g.index(i, j, k)] == label) {
          sum += g.position(i, j, k);
          ++n;
        }
  return n ? sum / double(n) : sum;
}

/// Vertical extent [m] of all lung voxels (centre to centre plus one voxel).
double lung_height(const LabelImage& img) {
  const auto& g = img.geometry;
  int k_lo = g.size[2], k_hi = -1;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i)
        if (img.labels[g.index(i, j, k)]) k_lo = std::min(k_lo, k), k_hi = std::max(k_hi, k);
  return (k_hi - k_lo + 1) * g.spacing.z;
}

bool is_right(std::uint8_t l) { return l >= 1 && l <= 3; }
bool is_left(std::uint8_t l) { return l >= 4 && l <= 5; }

TEST(SyntheticSubject, LobarFractionsMatchYamada2020) {
  const auto ref = yamada_supine_mean_pct();
  const Census c = census(default_image());
  for (int l = 0; l < kLobeCount; ++l) {
    const double target = ref.at(std::string(kLobeNames[l]));
    // The issue asks for 1.5 percentage points; the order-statistic fissures give ~0.1.
    EXPECT_NEAR(c.pct(l + 1), target, 1.5) << kLobeNames[l];
    EXPECT_NEAR(c.pct(l + 1), target, 0.5) << kLobeNames[l];
  }
}

TEST(SyntheticSubject, RightLungShareMatchesYamada2020) {
  const auto ref = yamada_supine_mean_pct();
  const Census c = census(default_image());
  EXPECT_NEAR(c.right_pct(), ref.at("right_lung"), 0.5);
  EXPECT_GE(c.right_pct(), 52.0);
  EXPECT_LE(c.right_pct(), 55.0);
}

TEST(SyntheticSubject, TotalVolumeEqualsGasVolume) {
  const auto& img = default_image();
  const double volume = double(census(img).lung()) * img.geometry.voxel_volume();
  EXPECT_GE(volume, 3.3e-3);
  EXPECT_LE(volume, 3.8e-3);
  EXPECT_NEAR(volume / 3.5e-3, 1.0, 0.01);
  EXPECT_TRUE(img.gas_fraction.empty()) << "synthetic lungs are all gas: labelled volume = gas volume";
}

TEST(SyntheticSubject, EachLobeIsOneSixConnectedComponent) {
  for (Lobe l : kLobes) EXPECT_EQ(component_count(default_image(), std::uint8_t(l)), 1) << lobe_name(l);
}

TEST(SyntheticSubject, LabelsAreLobeCodesOrZero) {
  const Census c = census(default_image());
  long long all = 0;
  for (long long n : c.count) all += n;
  EXPECT_EQ(all, (long long)default_image().labels.size()) << "a label outside 0..5";
  for (int l = 1; l <= 5; ++l) EXPECT_GT(c.count[l], 0);
}

TEST(SyntheticSubject, RightLungAtNegativeXAndLungsNeverTouch) {
  const auto& img = default_image();
  const auto& g = img.geometry;
  long long touching = 0, wrong_side = 0;
  double min_abs_x = 1;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const std::uint8_t l = img.labels[g.index(i, j, k)];
        if (!l) continue;
        const double x = g.position(i, j, k).x;
        min_abs_x = std::min(min_abs_x, std::fabs(x));
        if ((is_right(l) && x >= 0) || (is_left(l) && x <= 0)) ++wrong_side;
        if (!is_right(l)) continue;
        // No left voxel among the 26 neighbours of any right voxel: a gap of at least one empty voxel.
        for (int c = -1; c <= 1; ++c)
          for (int b = -1; b <= 1; ++b)
            for (int a = -1; a <= 1; ++a)
              if (g.inside(i + a, j + b, k + c) && is_left(img.labels[g.index(i + a, j + b, k + c)])) ++touching;
      }
  EXPECT_EQ(wrong_side, 0);
  EXPECT_EQ(touching, 0);
  // Mediastinum at least 2 voxels wide: every lung voxel centre at least one voxel from x = 0.
  EXPECT_GE(min_abs_x, g.spacing.x * 0.99);
}

TEST(SyntheticSubject, GridBoundsLungsWithTwoVoxelMargin) {
  const auto& img = default_image();
  const auto& g = img.geometry;
  ASSERT_EQ(img.labels.size(), g.voxel_count());
  for (int d = 0; d < 3; ++d) EXPECT_DOUBLE_EQ(g.spacing[d], 2e-3);
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  EXPECT_EQ(g.direction, identity);
  for (int axis = 0; axis < 3; ++axis) {
    // Lung voxels per slice along this axis.
    std::vector<long long> per_slice(std::size_t(g.size[axis]), 0);
    for (int k = 0; k < g.size[2]; ++k)
      for (int j = 0; j < g.size[1]; ++j)
        for (int i = 0; i < g.size[0]; ++i)
          if (img.labels[g.index(i, j, k)]) ++per_slice[std::size_t(axis == 0 ? i : axis == 1 ? j : k)];
    const std::size_t n = per_slice.size();
    ASSERT_GE(n, 6u);
    EXPECT_EQ(per_slice[0] + per_slice[1] + per_slice[n - 1] + per_slice[n - 2], 0) << "axis " << axis;
    EXPECT_GT(per_slice[2], 0) << "axis " << axis;
    EXPECT_GT(per_slice[n - 3], 0) << "axis " << axis;
  }
}

TEST(SyntheticSubject, LobesLieWhereAnatomySaysTheyDo) {
  const auto& img = default_image();
  const Vec3 rul = centroid(img, 1), rml = centroid(img, 2), rll = centroid(img, 3);
  const Vec3 lul = centroid(img, 4), lll = centroid(img, 5);
  // LPS: y posterior, z superior.
  EXPECT_GT(rul.z, rml.z);  // horizontal fissure: RUL above RML
  EXPECT_LT(rml.y, rll.y);  // RML anterior of RLL
  EXPECT_LT(rml.y, rul.y);  // RML is the anterior lobe of the right lung
  EXPECT_GT(rul.z, rll.z);  // oblique fissure: upper lobe above, lower lobe below and behind
  EXPECT_GT(rll.y, rul.y);
  EXPECT_GT(lul.z, lll.z);
  EXPECT_GT(lll.y, lul.y);
  for (const Vec3& c : {rul, rml, rll}) EXPECT_LT(c.x, 0);
  for (const Vec3& c : {lul, lll}) EXPECT_GT(c.x, 0);
}

TEST(SyntheticSubject, LungHeightIsAboutFifteenPercentOfBodyHeight) {
  const double h = lung_height(default_image());
  EXPECT_GT(h / 1.75, 0.13);
  EXPECT_LT(h / 1.75, 0.18);
}

TEST(SyntheticSubject, RightDiaphragmDomeIsHigherThanLeft) {
  // The diaphragmatic surface is the lowest lung voxel of each column. Compare its median height over
  // the columns behind the heart (y > 25 mm) in the middle third of each lung's width. Liver: the right
  // dome stands higher.
  const auto& img = default_image();
  const auto& g = img.geometry;
  std::array<double, 2> x_lo{1, 1}, x_hi{-1, -1};
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i)
        if (const std::uint8_t l = img.labels[g.index(i, j, k)]) {
          const int s = is_right(l) ? 0 : 1;
          const double x = g.position(i, j, k).x;
          x_lo[s] = std::min(x_lo[s], x), x_hi[s] = std::max(x_hi[s], x);
        }
  std::array<std::vector<double>, 2> floor;
  for (int j = 0; j < g.size[1]; ++j)
    for (int i = 0; i < g.size[0]; ++i) {
      const Vec3 p = g.position(i, j, 0);
      if (p.y < 0.025) continue;
      for (int k = 0; k < g.size[2]; ++k) {
        const std::uint8_t l = img.labels[g.index(i, j, k)];
        if (!l) continue;
        const int s = is_right(l) ? 0 : 1;
        const double w = x_hi[s] - x_lo[s];
        if (p.x > x_lo[s] + w / 3 && p.x < x_hi[s] - w / 3) floor[s].push_back(g.position(i, j, k).z);
        break;
      }
    }
  std::array<double, 2> median{};
  for (int s = 0; s < 2; ++s) {
    ASSERT_FALSE(floor[s].empty());
    std::nth_element(floor[s].begin(), floor[s].begin() + std::ptrdiff_t(floor[s].size() / 2), floor[s].end());
    median[s] = floor[s][floor[s].size() / 2];
  }
  EXPECT_GT(median[0] - median[1], 0.010) << "right " << median[0] << " m, left " << median[1] << " m";
}

TEST(SyntheticSubject, HeartNotchIndentsLeftLungAnteromedially) {
  // Mirror-image counts of the antero-medial lower region (|x| < 60 mm, anterior third, lower half):
  // the heart (two thirds left of the midline) leaves much less lung there on the left.
  const auto& img = default_image();
  const auto& g = img.geometry;
  const Vec3 lo = g.position(0, 0, 0), hi = g.position(g.size[0] - 1, g.size[1] - 1, g.size[2] - 1);
  const double y_cut = lo.y + (hi.y - lo.y) / 3, z_cut = lo.z + (hi.z - lo.z) / 2;
  std::array<long long, 2> n{0, 0};
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const std::uint8_t l = img.labels[g.index(i, j, k)];
        const Vec3 p = g.position(i, j, k);
        if (l && std::fabs(p.x) < 0.060 && p.y < y_cut && p.z < z_cut) ++n[is_right(l) ? 0 : 1];
      }
  EXPECT_LT(double(n[1]), 0.6 * double(n[0])) << "right " << n[0] << ", left " << n[1];
}

TEST(SyntheticSubject, DefaultLobarTargetsAreTheYamada2020SupineMeans) {
  // The defaults of subject.synthetic.fraction_*_pct (SyntheticOptions{}) are the published means.
  const auto ref = yamada_supine_mean_pct();
  const SyntheticOptions o;
  for (int l = 0; l < kLobeCount; ++l)
    EXPECT_NEAR(o.lobe_fraction_target[l], ref.at(std::string(kLobeNames[l])) / 100, 1e-12) << kLobeNames[l];
}

TEST(SyntheticSubject, SizeFollowsGasVolume) {
  auto o = default_options();
  o.voxel_size = 3e-3;
  o.gas_volume = 2.5e-3;
  const LabelImage small = make_synthetic_lungs(o);
  o.gas_volume = 5.0e-3;
  const LabelImage large = make_synthetic_lungs(o);
  const double vs = double(census(small).lung()) * small.geometry.voxel_volume();
  const double vl = double(census(large).lung()) * large.geometry.voxel_volume();
  EXPECT_NEAR(vs / 2.5e-3, 1.0, 0.01);
  EXPECT_NEAR(vl / 5.0e-3, 1.0, 0.01);
  // Same shape, scaled: lengths grow as the cube root of the volume.
  EXPECT_NEAR(lung_height(large) / lung_height(small), std::cbrt(2.0), 0.03);
}

TEST(SyntheticSubject, TallerSubjectHasLongerSlimmerLungsAtSameVolume) {
  auto o = default_options();
  o.voxel_size = 3e-3;
  o.height = 1.55;
  const LabelImage short_one = make_synthetic_lungs(o);
  o.height = 1.95;
  const LabelImage tall_one = make_synthetic_lungs(o);
  for (const LabelImage* img : {&short_one, &tall_one})
    EXPECT_NEAR(double(census(*img).lung()) * img->geometry.voxel_volume() / 3.5e-3, 1.0, 0.01);
  EXPECT_NEAR(lung_height(tall_one) / lung_height(short_one), std::pow(1.95 / 1.55, 2.0 / 3.0), 0.03);
  EXPECT_LT(tall_one.geometry.size[0], short_one.geometry.size[0]);
}

TEST(SyntheticSubject, CustomLobarFractionsAreHonoured) {
  auto o = default_options();
  o.voxel_size = 2.5e-3;
  o.lobe_fraction_target = {0.200, 0.093, 0.243, 0.231, 0.233};  // RUL 20 %, right lung still 53.6 %
  const LabelImage img = make_synthetic_lungs(o);
  const Census c = census(img);
  for (int l = 0; l < kLobeCount; ++l) EXPECT_NEAR(c.pct(l + 1), 100 * o.lobe_fraction_target[l], 0.5) << kLobeNames[l];
  for (Lobe l : kLobes) EXPECT_EQ(component_count(img, std::uint8_t(l)), 1) << lobe_name(l);
}

TEST(SyntheticSubject, ExtremeRightLeftSplitsAreHonoured) {
  auto o = default_options();
  o.voxel_size = 3e-3;
  for (const std::array<double, 5>& t : {std::array<double, 5>{0.12, 0.08, 0.20, 0.30, 0.30},    // right 40 %
                                         std::array<double, 5>{0.25, 0.10, 0.30, 0.175, 0.175}}) {  // right 65 %
    o.lobe_fraction_target = t;
    const LabelImage img = make_synthetic_lungs(o);
    const Census c = census(img);
    EXPECT_NEAR(c.right_pct(), 100 * (t[0] + t[1] + t[2]), 0.5);
    for (int l = 0; l < kLobeCount; ++l) EXPECT_NEAR(c.pct(l + 1), 100 * t[l], 0.5) << kLobeNames[l];
    for (Lobe l : kLobes) EXPECT_EQ(component_count(img, std::uint8_t(l)), 1) << lobe_name(l);
  }
}

TEST(SyntheticSubject, TargetsHoldFromFineToCoarseVoxels) {
  auto o = default_options();
  for (double voxel : {1.5e-3, 4e-3, 8e-3}) {
    o.voxel_size = voxel;
    const LabelImage img = make_synthetic_lungs(o);
    const Census c = census(img);
    EXPECT_NEAR(double(c.lung()) * img.geometry.voxel_volume() / o.gas_volume, 1.0, 0.01) << voxel;
    for (int l = 0; l < kLobeCount; ++l)
      EXPECT_NEAR(c.pct(l + 1), 100 * o.lobe_fraction_target[l], 1.5) << kLobeNames[l] << " at " << voxel;
    for (Lobe l : kLobes) EXPECT_EQ(component_count(img, std::uint8_t(l)), 1) << lobe_name(l) << " at " << voxel;
  }
}

TEST(SyntheticSubject, IsDeterministicForAnyThreadCount) {
  auto o = default_options();
  o.voxel_size = 3e-3;
  const int threads = thread_count();
  set_thread_count(1);
  const LabelImage one = make_synthetic_lungs(o);
  set_thread_count(std::max(2, threads));
  const LabelImage many = make_synthetic_lungs(o);
  const LabelImage again = make_synthetic_lungs(o);
  set_thread_count(threads);
  EXPECT_EQ(one.geometry.size, many.geometry.size);
  EXPECT_EQ(one.geometry.origin.x, many.geometry.origin.x);
  EXPECT_EQ(one.geometry.origin.y, many.geometry.origin.y);
  EXPECT_EQ(one.geometry.origin.z, many.geometry.origin.z);
  EXPECT_TRUE(one.labels == many.labels);
  EXPECT_TRUE(many.labels == again.labels);
}

/// The options must be rejected with an InputError whose message names `field`.
void expect_input_error(const SyntheticOptions& o, const std::string& field) {
  try {
    make_synthetic_lungs(o);
    ADD_FAILURE() << "no InputError for " << field;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SyntheticSubject, InvalidOptionsThrowInputErrorNamingTheField) {
  const auto base = default_options();
  for (double h : {0.0, -1.75, 0.5, 3.0, kNaN}) {
    auto o = base;
    o.height = h;
    expect_input_error(o, "height_cm");
  }
  for (double v : {0.0, -3.5e-3, 0.1e-3, 50e-3, kInf}) {
    auto o = base;
    o.gas_volume = v;
    expect_input_error(o, "gas_volume_mL");
  }
  for (double v : {0.0, -2e-3, 0.1e-3, 20e-3, kNaN}) {
    auto o = base;
    o.voxel_size = v;
    expect_input_error(o, "voxel_size_mm");
  }
  {
    auto o = base;  // valid voxel edge, but too coarse for a small lung
    o.gas_volume = 1.0e-3;
    o.voxel_size = 8e-3;
    expect_input_error(o, "voxel_size_mm");
  }
  {
    auto o = base;
    o.lobe_fraction_target[1] = -0.093;
    expect_input_error(o, "fraction_RML_pct");
  }
  {
    auto o = base;
    o.lobe_fraction_target[4] = kNaN;
    expect_input_error(o, "fraction_LLL_pct");
  }
  {
    auto o = base;
    o.lobe_fraction_target = {0.2, 0.2, 0.2, 0.2, 0.3};  // sums to 110 %
    expect_input_error(o, "sum");
  }
  {
    auto o = base;
    o.lobe_fraction_target = {0.30, 0.20, 0.30, 0.10, 0.10};  // right lung 80 %
    expect_input_error(o, "right lung share");
  }
  {
    const SyntheticOptions zero{0, 0, 0, {}};  // all zero is not a valid subject
    EXPECT_THROW((void)make_synthetic_lungs(zero), InputError);
  }
}

}  // namespace
}  // namespace lungdose::geometry
