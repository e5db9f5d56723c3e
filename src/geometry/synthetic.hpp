#pragma once
/// The built-in synthetic adult (docs/MODEL.md section 1): two lungs with diaphragm domes, mediastinum and heart
/// notch, five lobes split by oblique and horizontal fissures, as a label image (labels 1..5 = RUL..LLL).
/// Lobar fractions follow the targets in the options (default Yamada et al. 2020, Respiration 99:598,
/// Table 3, supine means: RUL 17.9, RML 9.3, RLL 26.5, LUL 23.1, LLL 23.2 %; right lung 53.6 %).
///
/// Shape (design frame, LPS metres, x = 0 the mid-sagittal plane, z = 0 the widest lung section): each
/// lung is a rounded-apex cap (section radius sqrt(1 - t^2.5) at height fraction t) standing on an
/// elliptic cylinder whose floor is the diaphragm dome, falling as rho^3 with the normalised distance rho
/// from its summit (right dome about 18 mm higher: liver); the summit lies anterior of the section centre,
/// so the costophrenic recesses are deepest posteriorly. The mediastinum (a slab around x = 0, the vertebral body behind it and the
/// heart, two thirds left of the midline and reaching the anterior chest wall) is carved out; the heart
/// leaves the cardiac impression on both lungs and the cardiac notch in the antero-inferior, medial part
/// of the left lung. Fissures are planes: the oblique fissures rise posteriorly (right 50 deg, left 55 deg
/// to the horizontal), the right horizontal fissure is nearly horizontal. Their offsets are the order
/// statistics of the fissure functions over the lung voxels, so every lobe gets its target share to one
/// voxel; the total volume and the right/left split are solved by fixed-point iteration on a global
/// scale factor and on the lateral extent of the left lung (solved: the left lung ~17 % narrower than
/// the right, which is "shorter and wider"). A lobe fragment not 6-connected to the rest of its lobe
/// (single voxels at 2 mm) joins the lobe it touches most, or is dropped when it touches no lung.
///
/// Body height: a taller subject of the same gas volume gets proportionally longer, slimmer lungs:
/// vertical lengths scale by s (H / 1.75 m)^(2/3), horizontal ones by s (H / 1.75 m)^(-1/3), with s solved
/// for the volume. At H = 1.75 m and 3.5 L the lungs are 0.16 H tall (apex to posterior recess).
#include "geometry/label_image.hpp"
#include "geometry/options.hpp"

namespace lungdose::geometry {

/// Limits of the synthetic subject beyond the ranges of its keys (geometry/options.cpp).
inline constexpr double kSyntheticMinVoxelsPerLung = 2000; ///< gas_volume / voxel_size^3 / 2 at least
inline constexpr double kSyntheticMaxVoxels = 5e7;         ///< gas_volume / voxel_size^3 at most
inline constexpr double kSyntheticMinRightShare = 0.40;    ///< RUL + RML + RLL target in [0.40, 0.65]
inline constexpr double kSyntheticMaxRightShare = 0.65;

/// Throws InputError naming the field (case-file key), its value and the valid range when any option
/// is out of the range of its key (synthetic_option_keys()) or the checks across them fail: at least
/// kSyntheticMinVoxelsPerLung voxels per lung, at most kSyntheticMaxVoxels in all, lobe fractions
/// summing to 1 within 0.005 and a right-lung share in [kSyntheticMinRightShare, kSyntheticMaxRightShare].
void validate_synthetic_options(const SyntheticOptions& opts);

/// Build the synthetic lungs. Deterministic (same image for any thread count).
/// @pre validate_synthetic_options(opts) passes (it is called here; InputError otherwise).
/// @post every voxel labelled 1..5 or 0; lobes disjoint, each one 6-connected component; no voxel of
///       one lung 6- or 26-adjacent to the other (mediastinum gap >= 2 voxels); total labelled volume
///       ~ opts.gas_volume (within ~0.2 % at 2 mm); lobar shares of the labelled volume = targets
///       (normalised to sum 1) within ~0.1 percentage point; identity direction; the grid bounds the
///       lungs with a 2-voxel margin of label 0 on every side.
LabelImage make_synthetic_lungs(const SyntheticOptions& opts);

}  // namespace lungdose::geometry
