#pragma once
/// Options of the subject stage (case file section [subject]). SI units; defaults live in the schema
/// (src/config/schema_subject.cpp), the single source of truth.
#include <array>
#include <map>
#include <string>

namespace lungdose::geometry {

enum class SubjectSource { Synthetic, LabelImage, Surfaces };
enum class Posture { Upright, Supine };
/// How the label image's values name the lobes: by subject.label_map (one value per lobe), or by the
/// Chest Imaging Platform's region codes (image_io.hpp, kCipRegionLobes).
enum class LabelScheme { Values, Cip };
/// A built-in region mask (e.g. disease) for subjects without a mask file.
enum class BuiltinRegion {
  None,
  /// Basal-peripheral parts of both lower lobes (the typical distribution of idiopathic pulmonary
  /// fibrosis): lower-lobe voxels in peripheral shells 6-10 below the lobe's median height.
  BasalPeripheralLowerLobes,
};

struct SyntheticOptions {
  double height = 0;           ///< body height [m]; scales the lung shape
  double gas_volume = 0;       ///< total gas volume at the imaged state [m^3] (mean tidal breath-hold)
  double voxel_size = 0;       ///< voxel edge [m]
  std::array<double, 5> lobe_fraction_target{};  ///< target lobar fractions (RUL..LLL), sum 1
};

struct SubjectOptions {
  SubjectSource source = SubjectSource::Synthetic;
  Posture posture = Posture::Upright;
  SyntheticOptions synthetic;
  std::string label_image;     ///< path of a lobe label image (.nii, .nii.gz, .nrrd, .seg.nrrd, .mha, .mhd)
  std::map<std::string, int> label_map;   ///< lobe name -> label value in the image (LabelScheme::Values)
  LabelScheme label_scheme = LabelScheme::Values;
  std::array<std::string, 5> lobe_surfaces;  ///< STL path per lobe (RUL..LLL)
  double surface_unit = 1e-3;  ///< length unit of STL coordinates [m] (1e-3: millimetres)
  double surface_voxel_size = 2e-3;  ///< voxel edge used to voxelise surfaces [m]
  std::string ct_image;        ///< optional CT in HU on the label grid
  std::string region_mask;     ///< optional region/disease mask on the label grid
  BuiltinRegion builtin_region = BuiltinRegion::None;  ///< used when region_mask is empty
  std::string name;            ///< subject id for reports
  std::string case_dir;        ///< directory relative paths are resolved against
};

}  // namespace lungdose::geometry
