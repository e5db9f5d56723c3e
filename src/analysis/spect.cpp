#include "analysis/spect.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "analysis/placement.hpp"
#include "core/error.hpp"

namespace lungdose::analysis {

namespace {

/// Offset of the first voxel of line `line` along `axis`, and the stride between its voxels.
struct LineLayout {
  std::size_t stride, lines;
  std::array<int, 3> size;
  int axis;
  std::size_t base(std::size_t l) const {
    if (axis == 0) return l * std::size_t(size[0]);
    if (axis == 1) return (l / std::size_t(size[0])) * std::size_t(size[0]) * size[1] + l % std::size_t(size[0]);
    return l;
  }
};

LineLayout layout(const geometry::ImageGeometry& grid, int axis) {
  const std::size_t nx = std::size_t(grid.size[0]), ny = std::size_t(grid.size[1]);
  return {axis == 0 ? 1 : (axis == 1 ? nx : nx * ny), grid.voxel_count() / std::size_t(grid.size[axis]), grid.size,
          axis};
}

/// One 1D pass along `axis` (0 = i, 1 = j, 2 = k) with the sampled, truncated Gaussian of standard
/// deviation `sigma_voxels` (in voxels of that axis).
std::vector<double> blur_axis_exact(const geometry::ImageGeometry& grid, const std::vector<double>& in, int axis,
                                    double sigma_voxels) {
  const int n = grid.size[axis];
  const int radius = int(std::ceil(kKernelTruncation * sigma_voxels));
  if (radius < 1 || n < 2) return in;
  std::vector<double> w(std::size_t(2 * radius + 1));
  double sum = 0;
  for (int k = -radius; k <= radius; ++k)
    sum += w[std::size_t(k + radius)] = std::exp(-0.5 * (k / sigma_voxels) * (k / sigma_voxels));
  for (auto& x : w) x /= sum;
  // Per source position, 1 / (kernel weight inside the line): 1 in the interior, > 1 at the borders.
  std::vector<double> inv_norm(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    double s = 0;
    for (int k = std::max(-radius, -i); k <= std::min(radius, n - 1 - i); ++k) s += w[std::size_t(k + radius)];
    inv_norm[std::size_t(i)] = 1.0 / s;
  }
  const LineLayout L = layout(grid, axis);
  std::vector<double> out(in.size(), 0.0);
  // Lines are independent, so the parallel loop gives the same result on any thread count.
#pragma omp parallel for schedule(static)
  for (std::int64_t line = 0; line < std::int64_t(L.lines); ++line) {
    const std::size_t base = L.base(std::size_t(line));
    for (int i = 0; i < n; ++i) {
      const double v = in[base + std::size_t(i) * L.stride];
      if (v == 0) continue;
      const double scaled = v * inv_norm[std::size_t(i)];
      for (int k = std::max(-radius, -i); k <= std::min(radius, n - 1 - i); ++k)
        out[base + std::size_t(i + k) * L.stride] += scaled * w[std::size_t(k + radius)];
    }
  }
  return out;
}

/// Fourth-order recursive approximation of the sampled Gaussian of standard deviation sigma [voxels]
/// (Deriche 1993): g(n) ~ sum_k alpha_k z_k^|n| over two complex-conjugate pole pairs
/// z = exp((-b +- i w) / sigma) with weights (a -+ i c) / 2, from the continuous fit
/// (a0 cos(w0 x) + a1 sin(w0 x)) e^(-b0 x) + (c0 cos(w1 x) + c1 sin(w1 x)) e^(-b1 x) of exp(-x^2 / 2),
/// scaled to unit sum. As a causal filter N+(z^-1) / D(z^-1) plus an anticausal one N-(z) / D(z):
///   y+[i] = sum_{m=0..3} n_m x[i-m] - sum_{m=1..4} d_m y+[i-m]
///   y-[i] = sum_{m=1..4} p_m x[i+m] - sum_{m=1..4} d_m y-[i+m],   y = y+ + y-.
struct Deriche {
  double n[4], p[5], d[5];  // p[0] unused; d[0] = 1
  explicit Deriche(double sigma) {
    using C = std::complex<double>;
    constexpr double a0 = 1.680, a1 = 3.735, b0 = 1.783, w0 = 0.6318;
    constexpr double c0 = -0.6803, c1 = -0.2598, b1 = 1.723, w1 = 1.997;
    C z[4], alpha[4];
    z[0] = std::exp(C(-b0, w0) / sigma), alpha[0] = C(a0, -a1) / 2.0;
    z[1] = std::conj(z[0]), alpha[1] = std::conj(alpha[0]);
    z[2] = std::exp(C(-b1, w1) / sigma), alpha[2] = C(c0, -c1) / 2.0;
    z[3] = std::conj(z[2]), alpha[3] = std::conj(alpha[2]);
    C sum = 0;  // sum over all n of alpha z^|n| = alpha (1 + z) / (1 - z)
    for (int k = 0; k < 4; ++k) sum += alpha[k] * (1.0 + z[k]) / (1.0 - z[k]);
    for (auto& a : alpha) a /= sum;
    // prod_j (1 - z_j t) and, for each k, prod_{j != k} (1 - z_j t), as polynomials in t.
    auto product = [&](int skip, C* out) {  // out[0..3] (or [0..4] when skip < 0)
      C c[5] = {1, 0, 0, 0, 0};
      int deg = 0;
      for (int j = 0; j < 4; ++j) {
        if (j == skip) continue;
        for (int m = deg + 1; m >= 1; --m) c[m] -= z[j] * c[m - 1];
        ++deg;
      }
      for (int m = 0; m <= deg; ++m) out[m] = c[m];
    };
    C den[5], num_causal[4] = {0, 0, 0, 0}, num_anti[5] = {0, 0, 0, 0, 0};
    product(-1, den);
    for (int k = 0; k < 4; ++k) {
      C part[4];
      product(k, part);
      for (int m = 0; m < 4; ++m) num_causal[m] += alpha[k] * part[m], num_anti[m + 1] += alpha[k] * z[k] * part[m];
    }
    for (int m = 0; m < 5; ++m) d[m] = den[m].real(), p[m] = num_anti[m].real();
    for (int m = 0; m < 4; ++m) n[m] = num_causal[m].real();
  }
};

/// Mirror index of a position of the padded line into [0, n) (reflecting boundary at -1/2 and n - 1/2).
int reflect(int i, int n) {
  for (;;) {
    if (i < 0)
      i = -1 - i;
    else if (i >= n)
      i = 2 * n - 1 - i;
    else
      return i;
  }
}

/// One recursive 1D pass along `axis` (see spect.hpp). In place.
void blur_axis_recursive(const geometry::ImageGeometry& grid, std::vector<double>& v, int axis, double sigma_voxels) {
  const int n = grid.size[axis];
  if (n < 2 || sigma_voxels <= 0) return;
  const Deriche c(sigma_voxels);
  const int pad = int(std::ceil(6 * sigma_voxels)) + 4;
  const int m = n + 2 * pad;
  const LineLayout L = layout(grid, axis);
#pragma omp parallel
  {
    // 4 zeros before and after the padded line: the recursions' zero state beyond its ends (exact, since
    // the padded signal is zero there).
    std::vector<double> xb(std::size_t(m) + 8), yc(std::size_t(m) + 8), ya(std::size_t(m) + 8);
#pragma omp for schedule(static)
    for (std::int64_t line = 0; line < std::int64_t(L.lines); ++line) {
      const std::size_t base = L.base(std::size_t(line));
      double in_sum = 0;
      bool any = false;
      for (int i = 0; i < n; ++i) {
        const double x = v[base + std::size_t(i) * L.stride];
        in_sum += x;
        any = any || x != 0;
      }
      if (!any) continue;  // a zero line stays zero
      std::fill(xb.begin(), xb.end(), 0.0);
      std::fill(yc.begin(), yc.end(), 0.0);
      std::fill(ya.begin(), ya.end(), 0.0);
      double* x = xb.data() + 4;
      double* yp = yc.data() + 4;
      double* ym = ya.data() + 4;
      for (int i = 0; i < n; ++i) x[pad + i] = v[base + std::size_t(i) * L.stride];
      for (int i = 0; i < m; ++i)
        yp[i] = c.n[0] * x[i] + c.n[1] * x[i - 1] + c.n[2] * x[i - 2] + c.n[3] * x[i - 3] - c.d[1] * yp[i - 1] -
                c.d[2] * yp[i - 2] - c.d[3] * yp[i - 3] - c.d[4] * yp[i - 4];
      for (int i = m - 1; i >= 0; --i)
        ym[i] = c.p[1] * x[i + 1] + c.p[2] * x[i + 2] + c.p[3] * x[i + 3] + c.p[4] * x[i + 4] - c.d[1] * ym[i + 1] -
                c.d[2] * ym[i + 2] - c.d[3] * ym[i + 3] - c.d[4] * ym[i + 4];
      for (int i = 0; i < m; ++i) yp[i] += ym[i];
      // Fold the padding back into the line (mirror at the border), then restore the line's mass.
      for (int i = 0; i < m; ++i)
        if (i < pad || i >= pad + n) yp[pad + reflect(i - pad, n)] += yp[i];
      double out_sum = 0;
      for (int i = 0; i < n; ++i) out_sum += yp[pad + i];
      const double scale = out_sum != 0 ? in_sum / out_sum : 1.0;
      for (int i = 0; i < n; ++i) v[base + std::size_t(i) * L.stride] = yp[pad + i] * scale;
    }
  }
}

}  // namespace

std::vector<double> gaussian_blur(const geometry::ImageGeometry& grid, std::vector<double> values, double fwhm,
                                  BlurKernel kernel) {
  LD_ASSERT(values.size() == grid.voxel_count(), "blur: {} values on a grid of {}", values.size(), grid.voxel_count());
  LD_ASSERT(std::isfinite(fwhm) && fwhm >= 0, "blur: FWHM {} m", fwhm);
  if (fwhm == 0 || values.empty()) return values;
  const double sigma = fwhm / kFwhmPerSigma;
  for (int axis = 0; axis < 3; ++axis) {
    const double s = sigma / grid.spacing[axis];
    const bool recursive =
        kernel == BlurKernel::Recursive || (kernel == BlurKernel::Auto && s >= kRecursiveMinSigma);
    if (recursive && s >= 0.5)  // the pole radius exp(-1.7 / s) stays well inside the unit circle
      blur_axis_recursive(grid, values, axis, s);
    else
      values = blur_axis_exact(grid, values, axis, s);
  }
  return values;
}

std::vector<double> gaussian_blur(const geometry::ImageGeometry& grid, std::vector<double> values, double fwhm) {
  return gaussian_blur(grid, std::move(values), fwhm, BlurKernel::Auto);
}

geometry::ImageGeometry spect_grid(const geometry::ImageGeometry& g, double spect_voxel, std::array<int, 3>& block) {
  LD_ASSERT(std::isfinite(spect_voxel) && spect_voxel >= 0, "SPECT voxel {} m", spect_voxel);
  geometry::ImageGeometry s = g;
  for (int a = 0; a < 3; ++a) {
    block[a] = spect_voxel > 0 ? std::max(1, int(std::lround(spect_voxel / g.spacing[a]))) : 1;
    s.size[a] = (g.size[a] + block[a] - 1) / block[a];
    s.spacing[a] = g.spacing[a] * block[a];
  }
  s.origin = g.position(0.5 * (block[0] - 1), 0.5 * (block[1] - 1), 0.5 * (block[2] - 1));
  return s;
}

SpectImages simulate_spect(const geometry::Subject& subject, const tree::AirwayTree& tree,
                           const particles::Outcomes& outcomes, const AnalysisOptions& options) {
  options.validate();
  SpectImages s;
  const auto& g = subject.image.geometry;
  s.grid = spect_grid(g, options.spect_voxel, s.block);
  s.fwhm = options.spect_fwhm;
  // SPECT voxel of every subject index along each axis.
  std::array<std::vector<std::int32_t>, 3> to_block;
  for (int a = 0; a < 3; ++a) {
    to_block[a].resize(std::size_t(g.size[a]));
    for (int i = 0; i < g.size[a]; ++i) to_block[a][std::size_t(i)] = i / s.block[a];
  }
  const std::size_t nx = std::size_t(g.size[0]), ny = std::size_t(g.size[1]);
  std::vector<double> mass(s.grid.voxel_count(), 0.0);
  if (!mass.empty())
    place_lung_deposits(subject, tree, outcomes, options.alveolar_placement, [&](std::int64_t v, double m) {
      if (v == kOffGrid) {
        s.off_grid_mass += m;
        return;
      }
      const auto u = std::size_t(v);
      mass[s.grid.index(to_block[0][u % nx], to_block[1][(u / nx) % ny], to_block[2][u / (nx * ny)])] += m;
    });
  for (double m : mass) s.placed_mass += m;
  s.density.assign(mass.begin(), mass.end());
  const auto blurred = gaussian_blur(s.grid, std::move(mass), s.fwhm);
  s.blurred.assign(blurred.begin(), blurred.end());
  return s;
}

}  // namespace lungdose::analysis
