#pragma once
/// Central (CT-visible) airways: the stems the space-filling growth starts from (DESIGN 3.2).
///
/// Template, fitted to the subject:
///  - trachea 18 mm x 120 mm (Weibel 1963 model A, generation 0), vertical (LPS +z), above the carina;
///  - carina: on the midline between the two lungs' medial surfaces, at the height from which the main
///    bronchi end (on average) at the height of the hila, antero-posteriorly midway between the hila.
///    The midline is the median, over the (y, z) cells (one voxel edge, at least 2 mm) within 30 mm
///    (antero-posterior) and 15 mm (cranio-caudal) of that point where both lungs are present, of the
///    midpoint between the right lung's medial-most and the left lung's medial-most voxel (bands doubled
///    until such cells exist);
///  - main bronchi from the carina, of the template's length and angle to the tracheal axis, turned
///    toward their hilum: right 14 mm x 25 mm at 25 deg, left 12 mm x 48 mm at 45 deg (Horsfield &
///    Cumming 1968; adult ranges right 20-25 mm at 20-30 deg, left 45-50 mm at 40-50 deg, kAdult* below).
///    Only where the lungs leave no room for such a bronchus (it would enter the other lung, leave the
///    image, or cross its own lung and leave it again) does it run to the hilum instead; that, a carina
///    inside a lung and template options outside the adult ranges are reported in TemplateFit::note
///    (tree_stats.json: central.main_bronchi_in_adult_range, central.main_bronchi_note);
///  - lobar bronchi from the main bronchi's ends toward each lobe: RUL and the bronchus intermedius
///    (-> RML, RLL) on the right, LUL and LLL on the left;
///  - segmental bronchi toward segment-like sub-regions of each lobe (Boyden 1955: RUL 3, RML 2, RLL 5,
///    LUL 4, LLL 4 by default), found by recursive balanced bisection of the lobe's voxels along their
///    principal axis (a 2-means-like split into equal-volume parts); each bisection is one branching, so
///    the central tree stays dichotomous.
///  Lobar and segmental bronchi take the Weibel A diameter of their generation (capped by the parent) and
///  a length of the Weibel A length of their generation, limited to 30-60 % of the distance to their
///  region's target (the region voxel nearest its centroid). A segmental bronchus always ends inside its
///  lobe, and its lobe is the label there.
///
/// Import: centrelines with radii from a JSON node/edge file (docs/tree_import.md) or VTK XML lines
/// (.vtp PolyData, .vtu UnstructuredGrid; a point or cell array named "radius"; ASCII or inline base64
/// binary). Chains of degree-2 nodes are merged into one straight airway between branch points.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/subject.hpp"
#include "tree/options.hpp"

namespace lungdose::tree {

/// A tree of straight central airways, parents before children, airway 0 the trachea (the root).
struct CentralAirways {
  std::vector<Vec3> node_position;                       ///< [m], LPS
  std::vector<std::int32_t> proximal_node, distal_node;  ///< node ids per airway
  std::vector<std::int32_t> parent;                      ///< kNone (-1) for airway 0; else < own id
  std::vector<double> radius;                            ///< [m], > 0, never larger than the parent's
  std::vector<std::string> name;                         ///< "trachea", "RUL bronchus", "RLL/3", ... or from the file
  /// Lobe (1..5) of each airway: a terminal's is the label at its distal node; an inner airway's is the
  /// common lobe of all terminals below it, or 0. Filled by assign_central_lobes().
  std::vector<std::uint8_t> lobe;
  std::string source;  ///< "template" or the imported file

  std::int32_t airway_count() const { return std::int32_t(parent.size()); }
  /// Number of children of each airway.
  std::vector<std::int32_t> child_counts() const;
};

/// Adult main bronchi: length [m] and angle to the tracheal axis [rad] (Horsfield & Cumming 1968:
/// right 20-25 mm at about 25 deg, left 45-50 mm at about 45 deg; angles taken as +-5 deg around those).
inline constexpr double kAdultRightMainLength[2] = {20e-3, 25e-3};
inline constexpr double kAdultLeftMainLength[2] = {45e-3, 50e-3};
inline constexpr double kAdultRightMainAngle[2] = {20 * 3.14159265358979323846 / 180, 30 * 3.14159265358979323846 / 180};
inline constexpr double kAdultLeftMainAngle[2] = {40 * 3.14159265358979323846 / 180, 50 * 3.14159265358979323846 / 180};

/// How the template was fitted (reported in tree_stats.json).
struct TemplateFit {
  Vec3 carina;                   ///< [m]
  double midline_x = 0;          ///< midline between the lungs' medial surfaces near the carina [m]
  double right_medial_x = 0;     ///< median x of the right lung's medial surface there [m]
  double left_medial_x = 0;      ///< median x of the left lung's medial surface there [m]
  int medial_cells = 0;          ///< (y, z) cells the medians are taken over (0: none, see note)
  double right_main_length = 0;  ///< [m] as built
  double right_main_angle = 0;   ///< to the tracheal axis [rad]
  double left_main_length = 0;   ///< [m]
  double left_main_angle = 0;    ///< [rad]
  bool main_bronchi_adult = false;  ///< both main bronchi within the kAdult* ranges
  std::string note;                 ///< why not, or what else the lungs forced ("" when nothing)
};

/// Fit the central airway template to the subject's hila and lobes. Lobes are assigned.
/// @pre every lobe has voxels. @post every terminal ends inside its lobe.
CentralAirways fit_central_airways(const geometry::Subject& subject, const TreeOptions& opts,
                                   TemplateFit* fit = nullptr);

/// Read centrelines with radii (.json, .vtp or .vtu). Coordinates are multiplied by `length_unit`
/// [m per file unit] unless a JSON file names its own "length_unit". Checks the file on its own: throws
/// InputError naming the file and the field for a missing or malformed file, a radius <= 0 or larger
/// than its parent's, a zero-length edge, a cycle, or a graph not connected to the root.
CentralAirways read_central_airways(const std::string& path, double length_unit);

/// Assign lobes (see CentralAirways::lobe) and check the airways against the subject: throws InputError
/// naming `source` when a terminal airway ends outside the lungs or a lobe has no terminal airway.
void assign_central_lobes(CentralAirways& airways, const geometry::Subject& subject);

/// The central airways in the JSON node/edge format of docs/tree_import.md (millimetres).
nlohmann::json central_airways_to_json(const CentralAirways& airways);

}  // namespace lungdose::tree
