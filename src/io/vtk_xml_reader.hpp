#pragma once
/// Reader for VTK XML serial files (.vtp PolyData, .vtu UnstructuredGrid, .vti ImageData) as VTK and
/// ParaView write them (VTK File Formats, VTK User's Guide 11th ed., "XML File Formats"):
///  - data: format="ascii", "binary" (inline base64) and "appended" (the <AppendedData> block, raw or
///    base64 encoding), every array header and block encoded together or separately;
///  - header_type UInt32 (the default) or UInt64; byte_order LittleEndian (BigEndian is rejected);
///  - compressor vtkZLibDataCompressor (the multi-block header: number of blocks, block size, last block
///    size, compressed size of each block), or none;
///  - numeric types Int8..UInt64, Float32, Float64; one <Piece>. FieldData and String arrays are skipped.
/// XML through pugixml, decompression through zlib. Every problem is an InputError naming the file, the
/// array or element and what is wrong (truncated block, bad zlib stream, wrong number of tuples, ...).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/label_image.hpp"

namespace lungdose::io {

/// One <DataArray> with its values in the file's own type.
struct VtkArray {
  using Values =
      std::variant<std::vector<std::int8_t>, std::vector<std::uint8_t>, std::vector<std::int16_t>,
                   std::vector<std::uint16_t>, std::vector<std::int32_t>, std::vector<std::uint32_t>,
                   std::vector<std::int64_t>, std::vector<std::uint64_t>, std::vector<float>, std::vector<double>>;
  std::string name;
  int components = 1;
  Values values;

  /// Number of values (tuples x components).
  std::size_t size() const;
  std::size_t tuples() const { return size() / std::size_t(components); }
  /// VTK type name ("Float32", "Int64", ...).
  const char* type_name() const;
  /// Every value converted to double.
  std::vector<double> to_doubles() const;
  /// The values if they are stored as T, else nullptr.
  template <class T>
  const std::vector<T>* get_if() const {
    return std::get_if<std::vector<T>>(&values);
  }
};

/// Cells as VTK stores them: the point ids of every cell one after another, and where each cell ends.
struct VtkCells {
  std::vector<std::int64_t> connectivity;  ///< point ids, each in [0, points)
  std::vector<std::int64_t> offsets;       ///< end of cell c in connectivity; non-decreasing
  std::vector<std::uint8_t> types;         ///< VTK cell type per cell (UnstructuredGrid only; 3 line, 4 polyline)
  std::size_t count() const { return offsets.size(); }
  /// Point ids of cell c: [begin, end) in connectivity.
  std::size_t begin(std::size_t c) const { return c == 0 ? 0 : std::size_t(offsets[c - 1]); }
  std::size_t end(std::size_t c) const { return std::size_t(offsets[c]); }
};

struct VtkDataSet {
  std::string path;
  std::string type;  ///< "PolyData", "UnstructuredGrid" or "ImageData"
  // PolyData and UnstructuredGrid: points in file units.
  std::vector<Vec3> points;
  VtkCells verts, lines, strips, polys;  ///< PolyData (cell order: verts, lines, strips, polys)
  VtkCells cells;                        ///< UnstructuredGrid
  // ImageData: the grid of the piece (position(i,j,k) = origin + D * diag(spacing) * (i,j,k), with voxel
  // (0,0,0) at the piece's first extent index), in file units.
  geometry::ImageGeometry image;
  std::array<int, 6> extent{0, -1, 0, -1, 0, -1};  ///< the piece's Extent
  std::vector<VtkArray> point_data, cell_data;

  std::size_t point_count() const;
  std::size_t cell_count() const;
  /// The array of that name (exact match), or nullptr.
  const VtkArray* point_array(std::string_view name) const;
  const VtkArray* cell_array(std::string_view name) const;
};

/// Read a VTK XML serial file. A .vtp/.vtu/.vti file name must hold PolyData/UnstructuredGrid/ImageData.
/// @throws InputError naming the file and the array or element for a missing, malformed, truncated or
///         unsupported file; every point/cell array is checked against the point/cell count.
VtkDataSet read_vtk_xml(const std::string& path);

}  // namespace lungdose::io
