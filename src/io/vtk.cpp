#include "io/vtk.hpp"

#include <zlib.h>

#include <cstring>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/base64.hpp"

namespace lungdose::io {

namespace {

/// Uncompressed bytes per zlib block (VTK's default block size).
constexpr std::size_t kBlockSize = 32768;

/// VTK "binary" inline encoding with vtkZLibDataCompressor (VTK XML file format, "Compressed data"):
/// base64 of the header [number of blocks, block size, size of the last block if partial (else 0),
/// compressed size of each block] (UInt64 each), followed by base64 of the compressed blocks. Blocks
/// are compressed independently, in parallel; the output does not depend on the thread count.
std::string encode(const unsigned char* data, std::size_t bytes) {
  const std::size_t blocks = (bytes + kBlockSize - 1) / kBlockSize;
  std::vector<std::vector<unsigned char>> packed(blocks);
  bool ok = true;
#pragma omp parallel for schedule(dynamic, 16) reduction(&& : ok)
  for (std::int64_t b = 0; b < std::int64_t(blocks); ++b) {
    const std::size_t begin = std::size_t(b) * kBlockSize, n = std::min(kBlockSize, bytes - begin);
    uLongf len = compressBound(uLong(n));
    packed[std::size_t(b)].resize(len);
    // Level 1: labels and masses compress ~50-1000x already; higher levels cost several times the time.
    ok = compress2(packed[std::size_t(b)].data(), &len, data + begin, uLong(n), 1) == Z_OK && ok;
    packed[std::size_t(b)].resize(len);
  }
  LD_ASSERT(ok, "zlib compression failed");
  std::vector<std::uint64_t> header{blocks, kBlockSize, bytes % kBlockSize};
  std::size_t total = 0;
  for (const auto& p : packed) header.push_back(p.size()), total += p.size();
  std::vector<unsigned char> body;
  body.reserve(total);
  for (const auto& p : packed) body.insert(body.end(), p.begin(), p.end());
  return base64_encode(reinterpret_cast<const unsigned char*>(header.data()), header.size() * sizeof(std::uint64_t)) +
         base64_encode(body.data(), body.size());
}

template <class T>
std::string encode(const std::vector<T>& v) {
  return encode(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(T));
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
     << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
        "compressor=\"vtkZLibDataCompressor\">\n"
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
     << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
        "compressor=\"vtkZLibDataCompressor\">\n"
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
