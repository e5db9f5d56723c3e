#pragma once
/// Stage 1 entry point: build the Subject from its options (synthetic, label image or surfaces).
#include "geometry/options.hpp"
#include "geometry/subject.hpp"

namespace lungdose::geometry {

/// Plausibility of a subject's lungs, checked once its label grid is built, because a wrong length unit
/// or voxel spacing scales the lung volume by 1000 per factor of 10 and still "runs":
///  - the lungs measure between kMinLungVolume and kMaxLungVolume, beyond human lungs at both ends
///    (functional residual capacity of a newborn: about 30 mL/kg, i.e. 0.1 L; total lung capacity of
///    the largest adults: about 10 L);
///  - every lobe holds at least kMinLobeShare of the lung volume (healthy adults: 6.6 % to 34 %,
///    Yamada et al. 2020, Respiration 99:598; data/reference/lobar_volume_fractions.csv).
///  - every lobe has at least kMinLobeVoxels voxels, a 2 x 2 x 2 block: fewer have no shape the central
///    airway template can follow (its bronchi aim at the lobe's voxel centres).
inline constexpr double kMinLungVolume = 0.1e-3;  ///< [m^3]
inline constexpr double kMaxLungVolume = 20e-3;   ///< [m^3]
inline constexpr double kMinLobeShare = 0.01;     ///< [-]
inline constexpr std::size_t kMinLobeVoxels = 8;

/// Relative paths in opts resolve against opts.case_dir. Throws InputError on bad input: unreadable or
/// inconsistent files, a voxel grid larger than the memory limit (core/memory.hpp; checked before it
/// is allocated, naming the input that makes it large), lungs or lobes outside the bounds above, a CT
/// in which a lobe holds no gas.
Subject build_subject(const SubjectOptions& opts);

}  // namespace lungdose::geometry
