#pragma once
/// Central airway centrelines from files (docs/tree_import.md): the JSON node/edge format and VTK XML
/// lines (.vtp PolyData lines, .vtu UnstructuredGrid line/polyline cells) with a radius array as point
/// or cell data, read into a tree::CentrelineGraph and imported with tree::central_airways_from_graph.
///
/// How a file becomes a graph:
///  - positions and radii are multiplied by `length_unit` [m per file unit] (a JSON "length_unit" wins);
///  - a radius given per edge (JSON edges[i].radius) or per cell (VTK CellData) is carried by a point
///    inserted at the middle of that edge (of each two-point cell; the interior points of a polyline cell
///    take the cell's radius), so an airway's median radius is the median of its edges' radii;
///  - a point without a radius of its own takes the mean radius of its edges (cells);
///  - VTK points at the same position (to 1e-6 file units) are merged (a junction repeated in every line
///    that meets there), with the mean of their radii; points on no line are ignored.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tree/central_airways.hpp"
#include "tree/centreline_graph.hpp"
#include "tree/options.hpp"

namespace lungdose::io {

/// Read a .json, .vtp or .vtu centreline file.
/// @param segment_name  if not null: the file's name for each graph segment ("" when none; JSON edges[i].name)
/// @throws InputError naming the file and the field or array for a missing, malformed or unsupported file.
tree::CentrelineGraph read_centreline_graph(const std::string& path, double length_unit,
                                            std::vector<std::string>* segment_name = nullptr);

/// read_centreline_graph + tree::central_airways_from_graph; an airway is named after the first named
/// edge (in file order) that became part of it.
tree::CentralAirways read_central_airways(const std::string& path, double length_unit,
                                          tree::CentrelineImportReport* report = nullptr);

/// tree.central_airways (resolved against tree.case_dir when relative) read and imported in
/// tree.central_airways_unit. @pre !opts.central_airways.empty()
tree::CentralAirways read_central_airways(const tree::TreeOptions& opts, tree::CentrelineImportReport* report);

/// Central airways in the JSON node/edge format of docs/tree_import.md (millimetres); read back by
/// read_central_airways into the same airways.
nlohmann::json central_airways_to_json(const tree::CentralAirways& airways);

}  // namespace lungdose::io
