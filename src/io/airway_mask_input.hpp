#pragma once
/// Central airways from a CT airway segmentation (tree.airway_mask): the mask is read here (io), its
/// centreline tree extracted by the tree stage (tree/airway_mask.hpp) and imported like a centreline
/// file (tree::central_airways_from_graph), so the space-filling growth starts from its terminals.
#include "geometry/subject.hpp"
#include "tree/airway_mask.hpp"
#include "tree/central_airways.hpp"
#include "tree/options.hpp"

namespace lungdose::io {

/// Read tree.airway_mask (resolved against tree.case_dir when relative) with label tree.airway_mask_label,
/// check it lies on the subject's grid, extract its centrelines against the subject's lobes and import them.
/// @pre !opts.airway_mask.empty()
/// @throws InputError naming the mask file for a missing or unreadable file, another grid than the
///         subject's (size, origin, spacing or direction), no lumen voxel, a largest component with no
///         voxel in the lungs, or an extracted tree that the import rejects.
tree::CentralAirways read_airway_mask(const tree::TreeOptions& opts, const geometry::Subject& subject,
                                      tree::CentrelineImportReport* import_report, tree::AirwayMaskReport* mask_report);

}  // namespace lungdose::io
