// Simulated SPECT: the Gaussian blur has the requested FWHM and conserves mass; the recursive Gaussian
// (Young & van Vliet 1995) matches the exact one; the SPECT grid holds the placed mass where it lies.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/spect.hpp"
#include "synthetic_case.hpp"

using namespace lungdose;
using namespace lungdose::analysis;
using lungdose::testing::kCm;
using lungdose::testing::OutcomeBuilder;
using lungdose::testing::voxel_centre;

namespace {

geometry::ImageGeometry cube(int n, Vec3 spacing) {
  geometry::ImageGeometry g;
  g.size = {n, n, n};
  g.spacing = spacing;
  return g;
}

/// FWHM [m] of the profile along `axis` through voxel (c, c, c), by linear interpolation of the
/// half-maximum crossings on both sides.
double profile_fwhm(const geometry::ImageGeometry& g, const std::vector<double>& v, int c, int axis) {
  auto at = [&](int t) {
    int idx[3] = {c, c, c};
    idx[axis] = t;
    return v[g.index(idx[0], idx[1], idx[2])];
  };
  const double half = at(c) / 2;
  auto crossing = [&](int step) {
    int t = c;
    while (at(t + step) > half) t += step;
    // Between t (above half) and t + step (below): linear interpolation.
    const double f = (at(t) - half) / (at(t) - at(t + step));
    return (t + step * f - c) * step;
  };
  return (crossing(+1) + crossing(-1)) * g.spacing[axis];
}

}  // namespace

TEST(Spect, PointSourceBlursToTheRequestedFwhm) {
  const auto g = cube(81, {1e-3, 1e-3, 1e-3});
  std::vector<double> v(g.voxel_count(), 0.0);
  v[g.index(40, 40, 40)] = 1.0;
  const double fwhm = 12e-3;
  const auto b = gaussian_blur(g, v, fwhm);
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(profile_fwhm(g, b, 40, axis), fwhm, 0.02 * fwhm) << "axis " << axis;
  // The second moment along x is sigma^2 (discrete sampling of a Gaussian with sigma = 5.1 voxels).
  double m2 = 0, m0 = 0;
  for (int i = 0; i < 81; ++i) {
    const double w = b[g.index(i, 40, 40)];
    m0 += w;
    m2 += w * (i - 40) * (i - 40);
  }
  const double sigma = fwhm / kFwhmPerSigma / 1e-3;
  EXPECT_NEAR(std::sqrt(m2 / m0), sigma, 0.01 * sigma);
}

TEST(Spect, AnisotropicVoxelsGetTheSameFwhmInMetres) {
  const auto g = cube(61, {1e-3, 1.5e-3, 2e-3});
  std::vector<double> v(g.voxel_count(), 0.0);
  v[g.index(30, 30, 30)] = 1.0;
  const auto b = gaussian_blur(g, v, 15e-3);
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(profile_fwhm(g, b, 30, axis), 15e-3, 0.03 * 15e-3) << "axis " << axis;
}

TEST(Spect, BlurConservesMassEvenAtTheGridBorder) {
  const auto g = cube(24, {2e-3, 2e-3, 2e-3});
  std::vector<double> v(g.voxel_count(), 0.0);
  // Random masses, many on the border faces and corners.
  double total = 0;
  for (std::size_t i = 0; i < v.size(); i += 7) {
    v[i] = 1.0 + double((i * 2654435761u) % 1000) / 1000.0;
    total += v[i];
  }
  v[g.index(0, 0, 0)] += 5;
  v[g.index(23, 23, 23)] += 5;
  total += 10;
  const auto b = gaussian_blur(g, v, 12e-3);
  double sum = 0;
  for (double x : b) sum += x;
  EXPECT_NEAR(sum, total, 1e-12 * total);
  // A zero FWHM leaves the image unchanged.
  EXPECT_EQ(gaussian_blur(g, v, 0.0), v);
}

TEST(Spect, ImagesHoldTheLungDepositedMass) {
  auto subject = lungdose::testing::make_subject([](int i, int, int) { return 0.5 + 0.05 * i; });
  const auto tree = lungdose::testing::make_tree(subject);
  OutcomeBuilder b;
  b.wall(0, {4.5 * kCm, 1.5 * kCm, 6 * kCm}, 1e-12);  // off the grid
  b.wall(1, voxel_centre(4, 1, 2), 2e-12);            // at its voxel
  b.alveolar(0, voxel_centre(1, 1, 3), 4e-12);        // spread over the RUL
  b.other(particles::Fate::MouthThroat, 8e-12).other(particles::Fate::Exhaled, 16e-12);
  AnalysisOptions o;
  o.spect_fwhm = 12e-3;
  o.spect_voxel = 0;  // on the subject's grid
  const auto s = simulate_spect(subject, tree, b.o, o);
  ASSERT_EQ(s.density.size(), subject.image.geometry.voxel_count());
  ASSERT_EQ(s.blurred.size(), s.density.size());
  EXPECT_NEAR(s.off_grid_mass, 1e-12, 1e-27);
  EXPECT_NEAR(s.placed_mass, 6e-12, 1e-24);
  double dsum = 0, bsum = 0;
  for (float x : s.density) dsum += x;
  for (float x : s.blurred) bsum += x;
  EXPECT_NEAR(dsum, 6e-12, 1e-6 * 6e-12);
  EXPECT_NEAR(bsum, 6e-12, 1e-6 * 6e-12);
  EXPECT_NEAR(s.density[subject.image.geometry.index(4, 1, 2)], 2e-12, 1e-6 * 2e-12);
  // RUL voxels (k = 3, i <= 4) share the alveolar 4e-12 kg by gas fraction 0.5 + 0.05 i; voxel (0,0,3):
  // weight 0.5 of a total 4 * (0.5 + 0.55 + 0.6 + 0.65 + 0.7) = 12.
  EXPECT_NEAR(s.density[subject.image.geometry.index(0, 0, 3)], 4e-12 * 0.5 / 12, 1e-6 * 4e-12);
  // The blur spreads: the peak drops.
  EXPECT_LT(s.blurred[subject.image.geometry.index(4, 1, 2)], s.density[subject.image.geometry.index(4, 1, 2)]);
}

namespace {

/// A line of n voxels of 1 mm along x (the other axes have one voxel and are not blurred).
geometry::ImageGeometry line(int n) {
  geometry::ImageGeometry g;
  g.size = {n, 1, 1};
  g.spacing = {1e-3, 1e-3, 1e-3};
  return g;
}

}  // namespace

TEST(Spect, RecursiveGaussianMatchesTheExactGaussian) {
  // A point source in the middle of a 1D line, blurred with sigma = 1..40 voxels by both kernels.
  // Tolerance: |recursive - exact| <= 1e-3 of the exact peak at every voxel (Deriche's fit of the
  // continuous Gaussian is within 8e-4 of its peak; measured here 3-5e-4); second moment within 0.5 %.
  for (double sigma : {1.0, 1.2, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0, 40.0}) {
    const int n = int(12 * sigma) + 41, c = n / 2;
    const auto g = line(n);
    std::vector<double> v(std::size_t(n), 0.0);
    v[std::size_t(c)] = 1.0;
    const double fwhm = sigma * kFwhmPerSigma * 1e-3;
    const auto exact = gaussian_blur(g, v, fwhm, BlurKernel::Exact);
    const auto rec = gaussian_blur(g, v, fwhm, BlurKernel::Recursive);
    double peak = 0, worst = 0, m0 = 0, m2 = 0;
    for (int i = 0; i < n; ++i) {
      peak = std::max(peak, exact[std::size_t(i)]);
      worst = std::max(worst, std::abs(rec[std::size_t(i)] - exact[std::size_t(i)]));
      m0 += rec[std::size_t(i)];
      m2 += rec[std::size_t(i)] * (i - c) * (i - c);
    }
    EXPECT_LE(worst, 1e-3 * peak) << "sigma " << sigma;
    EXPECT_NEAR(std::sqrt(m2 / m0), sigma, 0.005 * sigma) << "sigma " << sigma;
    EXPECT_NEAR(m0, 1.0, 1e-12) << "sigma " << sigma;
    std::printf("[recursive gaussian] sigma %.1f voxels: max |recursive - exact| = %.2e of the peak\n", sigma,
                worst / peak);
  }
}

TEST(Spect, RecursiveBlurHasTheRequestedFwhmAndConservesMassAtTheBorder) {
  // 3D point source, 12 mm FWHM on 1 mm voxels (sigma 5.1 voxels).
  const auto g = cube(81, {1e-3, 1e-3, 1e-3});
  std::vector<double> v(g.voxel_count(), 0.0);
  v[g.index(40, 40, 40)] = 1.0;
  const auto b = gaussian_blur(g, v, 12e-3, BlurKernel::Recursive);
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(profile_fwhm(g, b, 40, axis), 12e-3, 0.02 * 12e-3) << axis;
  // Masses on the faces, edges and corners of a small grid: none leaves it.
  const auto h = cube(20, {1e-3, 1e-3, 1e-3});
  std::vector<double> w(h.voxel_count(), 0.0);
  double total = 0;
  for (std::size_t i = 0; i < w.size(); i += 5) total += w[i] = 1.0 + double((i * 2654435761u) % 1000) / 1000.0;
  w[h.index(0, 0, 0)] += 5, w[h.index(19, 19, 19)] += 5, w[h.index(0, 19, 7)] += 5;
  total += 15;
  for (double fwhm : {12e-3, 40e-3}) {  // sigma 5 and 17 voxels, the latter wider than the grid
    const auto r = gaussian_blur(h, w, fwhm, BlurKernel::Recursive);
    double sum = 0, lowest = 0;
    for (double x : r) sum += x, lowest = std::min(lowest, x);
    EXPECT_NEAR(sum, total, 1e-12 * total) << fwhm;
    EXPECT_GE(lowest, -2e-4 * total) << "negative lobes stay tiny, FWHM " << fwhm;
  }
  // Auto picks the recursive kernel from 1 voxel of sigma on, the exact one below.
  EXPECT_EQ(gaussian_blur(g, v, 12e-3), b);
  EXPECT_EQ(gaussian_blur(g, v, 2e-3), gaussian_blur(g, v, 2e-3, BlurKernel::Exact));
}

TEST(Spect, SpectGridIsBlocksOfSubjectVoxelsWithTheSubjectsOrientation) {
  // A 0.6 mm grid, rotated 30 deg about z and shifted: 4 mm SPECT voxels are 7 x 7 x 7 blocks of 4.2 mm.
  geometry::ImageGeometry g;
  g.size = {100, 80, 60};
  g.spacing = {0.6e-3, 0.6e-3, 0.6e-3};
  g.origin = {-0.03, 0.02, -0.1};
  const double c = std::cos(0.5236), s = std::sin(0.5236);
  g.direction = {c, -s, 0, s, c, 0, 0, 0, 1};
  std::array<int, 3> block{};
  const auto sg = spect_grid(g, 4e-3, block);
  EXPECT_EQ(block, (std::array<int, 3>{7, 7, 7}));
  EXPECT_EQ(sg.size, (std::array<int, 3>{15, 12, 9}));  // ceil(100/7), ceil(80/7), ceil(60/7)
  EXPECT_NEAR(sg.spacing.x, 4.2e-3, 1e-15);
  EXPECT_EQ(sg.direction, g.direction);
  // Every subject voxel centre lies inside its block's SPECT voxel (within half a SPECT voxel of its
  // centre along each SPECT axis).
  for (int k = 0; k < g.size[2]; k += 7)
    for (int j = 0; j < g.size[1]; j += 3)
      for (int i = 0; i < g.size[0]; i += 5) {
        const Vec3 ci = sg.continuous_index(g.position(i, j, k));
        EXPECT_NEAR(ci.x, i / 7, 0.5 + 1e-9);
        EXPECT_NEAR(ci.y, j / 7, 0.5 + 1e-9);
        EXPECT_NEAR(ci.z, k / 7, 0.5 + 1e-9);
      }
  // 0 keeps the subject's grid; an edge coarser than 4 mm keeps its voxels (block 1).
  EXPECT_EQ(spect_grid(g, 0, block).size, g.size);
  g.spacing = {6e-3, 6e-3, 2e-3};
  EXPECT_EQ(spect_grid(g, 4e-3, block).size, (std::array<int, 3>{100, 80, 30}));
}

TEST(Spect, ImagesOnTheSpectGridHoldTheLungDepositedMassWhereItLies) {
  // The 1 cm test subject with 2 cm SPECT voxels: blocks of 2 x 2 x 2.
  auto subject = lungdose::testing::make_subject([](int i, int, int) { return 0.5 + 0.05 * i; });
  const auto tree = lungdose::testing::make_tree(subject);
  OutcomeBuilder b;
  b.wall(0, {4.5 * kCm, 1.5 * kCm, 6 * kCm}, 1e-12);  // off the grid
  b.wall(1, voxel_centre(4, 1, 2), 2e-12);            // subject voxel (4,1,2) -> SPECT voxel (2,0,1)
  b.alveolar(0, voxel_centre(1, 1, 3), 4e-12);        // spread over the RUL (k = 3, i <= 4)
  AnalysisOptions o;
  o.spect_fwhm = 12e-3;
  o.spect_voxel = 20e-3;
  const auto s = simulate_spect(subject, tree, b.o, o);
  EXPECT_EQ(s.grid.size, (std::array<int, 3>{5, 2, 2}));
  EXPECT_EQ(s.block, (std::array<int, 3>{2, 2, 2}));
  EXPECT_NEAR(s.grid.origin.x, 0.5 * kCm, 1e-15);
  ASSERT_EQ(s.density.size(), 20u);
  EXPECT_NEAR(s.off_grid_mass, 1e-12, 1e-27);
  EXPECT_NEAR(s.placed_mass, 6e-12, 1e-24);
  double dsum = 0, bsum = 0;
  for (float x : s.density) dsum += x;
  for (float x : s.blurred) bsum += x;
  EXPECT_NEAR(dsum, 6e-12, 1e-6 * 6e-12);
  EXPECT_NEAR(bsum, 6e-12, 1e-6 * 6e-12);
  // SPECT voxel (2,0,1) holds the wall deposit and the RUL voxels (4, 0..1, 3) of the alveolar one:
  // weights 0.7 each of a total 4 * (0.5 + 0.55 + 0.6 + 0.65 + 0.7) = 12.
  EXPECT_NEAR(s.density[s.grid.index(2, 0, 1)], 2e-12 + 4e-12 * 2 * 0.7 / 12, 1e-6 * 2e-12);
  // SPECT voxel (0,1,1): RUL voxels i = 0..1, j = 2..3, k = 3: weights 2 * (0.5 + 0.55) of 12.
  EXPECT_NEAR(s.density[s.grid.index(0, 1, 1)], 4e-12 * 2 * 1.05 / 12, 1e-6 * 4e-12);
}
