#pragma once
/// Simulated SPECT image (docs/MODEL.md section 4): the lung-deposited mass per voxel of a SPECT-like grid
/// (placement.hpp: airway deposits at their point, alveolar deposits over their cluster's voxels by gas
/// fraction or at their point), blurred by an isotropic Gaussian point spread function of a given full
/// width at half maximum, FWHM = 2 sqrt(2 ln 2) sigma ~ 2.3548 sigma, to mimic the resolution of a
/// clinical SPECT camera (about 10-15 mm FWHM). Written as NIfTI by io so that it can be laid over the
/// CT in any viewer.
///
/// SPECT grid: blocks of f_a x f_b x f_c voxels of the subject's grid, f along each axis the integer
/// nearest `spect_voxel` / voxel edge (at least 1; 0 = the subject's own grid), so that a 0.6 mm CT gets
/// 4.2 mm voxels for spect_voxel = 4 mm (clinical SPECT reconstructs at about 4-5 mm). The grid has the
/// subject's direction; its voxel (0, 0, 0) is the first block, whose centre is subject voxel
/// ((f_a - 1)/2, (f_b - 1)/2, (f_c - 1)/2); it covers the subject's grid (the last block of an axis may
/// reach past it). Every subject voxel lies in exactly one block, so the SPECT image holds exactly the
/// mass placed on the subject's grid.
///
/// The blur is separable (three 1D passes), mass-conserving (the blurred image holds the mass of the
/// unblurred one, to rounding), with one of two kernels per axis:
///  - exact: the Gaussian sampled at voxel centres, truncated at 4 sigma and normalised to sum 1; near
///    the grid border each source voxel's kernel is renormalised over the voxels inside the grid. Cost
///    O(N sigma). The reference; used below kRecursiveMinSigma voxels.
///  - recursive: the fourth-order recursive Gaussian of Deriche (1993), "Recursively implementing the
///    Gaussian and its derivatives", INRIA research report 1893 (its smoothing coefficients a0 = 1.68,
///    a1 = 3.735, b0 = 1.783, w0 = 0.6318, c0 = -0.6803, c1 = -0.2598, b1 = 1.723, w1 = 1.997), a causal
///    plus an anticausal pass over the line padded with zeros by 6 sigma + 4 voxels on each side (exact
///    zero start states); the part of the result in the padding is folded back into the line as by a
///    mirror at the grid border (reflecting boundary), and the line is scaled to its input sum (the
///    recursion's tail beyond the padding, ~1e-8 of the mass). Cost O(N), independent of sigma. Against
///    the exact kernel (tests/analysis/test_spect.cpp): within 1e-3 of the peak for sigma >= 1 voxel;
///    negative lobes below 2e-4 of the peak. Used from kRecursiveMinSigma voxels on, which includes the
///    default 12 mm FWHM on 4 mm SPECT voxels (sigma 1.2 voxels).
#include <array>
#include <vector>

#include "analysis/options.hpp"
#include "geometry/subject.hpp"
#include "particles/outcomes.hpp"
#include "tree/airway_tree.hpp"

namespace lungdose::analysis {

/// FWHM / sigma of a Gaussian: 2 sqrt(2 ln 2).
inline constexpr double kFwhmPerSigma = 2.3548200450309493;
/// The exact kernel is cut at this many standard deviations.
inline constexpr double kKernelTruncation = 4.0;
/// From this sigma (in voxels of an axis) on, the blur along that axis is recursive.
inline constexpr double kRecursiveMinSigma = 1.0;

struct SpectImages {
  geometry::ImageGeometry grid;  ///< the SPECT grid (see above)
  std::array<int, 3> block{1, 1, 1};  ///< subject voxels per SPECT voxel along each axis
  std::vector<float> density;    ///< deposited mass per SPECT voxel [kg], unblurred
  std::vector<float> blurred;    ///< density convolved with the PSF [kg per voxel]
  double fwhm = 0;               ///< FWHM of the PSF [m] (0 = no blur)
  double placed_mass = 0;        ///< mass on the grid [kg] (sum of density, in double)
  double off_grid_mass = 0;      ///< lung-deposited mass whose point lies off the subject's grid [kg]
};

/// The SPECT grid of a subject grid for a SPECT voxel edge [m] (0 = the subject's grid), and the block
/// factors (see above). @pre spect_voxel >= 0.
geometry::ImageGeometry spect_grid(const geometry::ImageGeometry& subject_grid, double spect_voxel,
                                   std::array<int, 3>& block);

/// Build both images. @pre as analyse_deposition. Throws InputError for invalid options.
SpectImages simulate_spect(const geometry::Subject& subject, const tree::AirwayTree& tree,
                           const particles::Outcomes& outcomes, const AnalysisOptions& options);

/// Blur `values` (one per voxel of `grid`, index order of ImageGeometry::index) by a Gaussian of
/// full width at half maximum `fwhm` [m] (>= 0; 0 returns the input): per axis the exact kernel below
/// kRecursiveMinSigma voxels, the recursive one from there on. Mass-conserving (see above).
std::vector<double> gaussian_blur(const geometry::ImageGeometry& grid, std::vector<double> values, double fwhm);

/// Kernel choice for tests and benchmarks (Auto: as gaussian_blur above).
enum class BlurKernel { Auto, Exact, Recursive };
std::vector<double> gaussian_blur(const geometry::ImageGeometry& grid, std::vector<double> values, double fwhm,
                                  BlurKernel kernel);

}  // namespace lungdose::analysis
