#pragma once
/// VTK XML writers (ParaView-readable): ImageData (.vti) and PolyData (.vtp) with point/cell arrays.
/// Inline binary data (base64, UInt64 headers), zlib-compressed in blocks of 32 KiB
/// (vtkZLibDataCompressor, as VTK and ParaView write it); files are written atomically.
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/label_image.hpp"

namespace lungdose::io {

/// A named data array: one value (or `components` values) per point/cell/voxel.
struct DataArray {
  std::string name;
  int components = 1;
  std::variant<std::vector<float>, std::vector<double>, std::vector<std::int32_t>, std::vector<std::uint8_t>> values;
};

/// Image data on `grid` (spacing, origin and direction) with voxel (point) arrays.
void write_vti(const std::string& path, const geometry::ImageGeometry& grid, const std::vector<DataArray>& point_data);

/// Poly data: points, optional line cells (pairs of point ids) and vertex cells (one per point if
/// `vertices_for_points`), with point and cell arrays. Cell arrays are per line (lines come first).
struct PolyData {
  std::vector<Vec3> points;
  std::vector<std::array<std::int32_t, 2>> lines;
  bool vertices_for_points = false;
  std::vector<DataArray> point_data;
  std::vector<DataArray> cell_data;
};
void write_vtp(const std::string& path, const PolyData& poly);

}  // namespace lungdose::io
