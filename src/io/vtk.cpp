#include "io/vtk.hpp"

#include <cstring>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/base64.hpp"

namespace lungdose::io {

namespace {

/// VTK "binary" inline encoding: base64 of (UInt64 byte count, then the raw bytes), as one block.
template <class T>
std::string encode(const std::vector<T>& v) {
  const std::uint64_t bytes = v.size() * sizeof(T);
  std::vector<unsigned char> buf(sizeof(bytes) + bytes);
  std::memcpy(buf.data(), &bytes, sizeof(bytes));
  if (bytes) std::memcpy(buf.data() + sizeof(bytes), v.data(), bytes);
  return base64_encode(buf.data(), buf.size());
}

template <class T> const char* vtk_type();
template <> const char* vtk_type<float>() { return "Float32"; }
template <> const char* vtk_type<double>() { return "Float64"; }
template <> const char* vtk_type<std::int32_t>() { return "Int32"; }
template <> const char* vtk_type<std::int64_t>() { return "Int64"; }
template <> const char* vtk_type<std::uint8_t>() { return "UInt8"; }

template <class T>
void write_array(std::ostream& os, const std::string& name, int components, const std::vector<T>& v) {
  os << "        <DataArray type=\"" << vtk_type<T>() << "\" Name=\"" << name << "\" NumberOfComponents=\"" << components
     << "\" format=\"binary\">\n          " << encode(v) << "\n        </DataArray>\n";
}

void write_arrays(std::ostream& os, const std::vector<DataArray>& arrays, std::size_t expected, const std::string& where,
                  const std::string& path) {
  for (const auto& a : arrays) {
    std::visit(
        [&](const auto& v) {
          LD_ASSERT(v.size() == expected * std::size_t(a.components), "{}: {} array '{}' has {} values, expected {}", path,
                    where, a.name, v.size(), expected * a.components);
          write_array(os, a.name, a.components, v);
        },
        a.values);
  }
}

}  // namespace

void write_vti(const std::string& path, const geometry::ImageGeometry& g, const std::vector<DataArray>& point_data) {
  std::ostringstream os;
  os.precision(17);
  const auto& d = g.direction;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
     << "  <ImageData WholeExtent=\"0 " << g.size[0] - 1 << " 0 " << g.size[1] - 1 << " 0 " << g.size[2] - 1
     << "\" Origin=\"" << g.origin.x << " " << g.origin.y << " " << g.origin.z << "\" Spacing=\"" << g.spacing.x << " "
     << g.spacing.y << " " << g.spacing.z << "\" Direction=\"" << d[0] << " " << d[1] << " " << d[2] << " " << d[3] << " "
     << d[4] << " " << d[5] << " " << d[6] << " " << d[7] << " " << d[8] << "\">\n"
     << "    <Piece Extent=\"0 " << g.size[0] - 1 << " 0 " << g.size[1] - 1 << " 0 " << g.size[2] - 1 << "\">\n"
     << "      <PointData>\n";
  write_arrays(os, point_data, g.voxel_count(), "point", path);
  os << "      </PointData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  write_file_atomic(path, os.str());
}

void write_vtp(const std::string& path, const PolyData& p) {
  std::ostringstream os;
  const std::size_t np = p.points.size(), nl = p.lines.size(), nv = p.vertices_for_points ? np : 0;
  os << "<?xml version=\"1.0\"?>\n"
     << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
     << "  <PolyData>\n    <Piece NumberOfPoints=\"" << np << "\" NumberOfVerts=\"" << nv << "\" NumberOfLines=\"" << nl
     << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  os << "      <PointData>\n";
  write_arrays(os, p.point_data, np, "point", path);
  os << "      </PointData>\n      <CellData>\n";
  write_arrays(os, p.cell_data, nl + nv, "cell", path);
  os << "      </CellData>\n      <Points>\n";
  std::vector<double> xyz(3 * np);
  for (std::size_t i = 0; i < np; ++i) {
    xyz[3 * i] = p.points[i].x;
    xyz[3 * i + 1] = p.points[i].y;
    xyz[3 * i + 2] = p.points[i].z;
  }
  write_array(os, "Points", 3, xyz);
  os << "      </Points>\n";
  // VTK orders cells as Verts, Lines, Strips, Polys: cell data of vertices come first.
  os << "      <Verts>\n";
  {
    std::vector<std::int64_t> conn(nv), off(nv);
    for (std::size_t i = 0; i < nv; ++i) { conn[i] = std::int64_t(i); off[i] = std::int64_t(i + 1); }
    write_array(os, "connectivity", 1, conn);
    write_array(os, "offsets", 1, off);
  }
  os << "      </Verts>\n      <Lines>\n";
  {
    std::vector<std::int64_t> conn(2 * nl), off(nl);
    for (std::size_t i = 0; i < nl; ++i) {
      conn[2 * i] = p.lines[i][0];
      conn[2 * i + 1] = p.lines[i][1];
      off[i] = std::int64_t(2 * i + 2);
    }
    write_array(os, "connectivity", 1, conn);
    write_array(os, "offsets", 1, off);
  }
  os << "      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  write_file_atomic(path, os.str());
}

}  // namespace lungdose::io
