#include "geometry/image_io.hpp"

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "geometry/lobe.hpp"
#include "geometry/options.hpp"

namespace lungdose::geometry {

namespace fs = std::filesystem;

namespace {

constexpr double kMillimetre = 1e-3;  // ITK geometry is in millimetres; lungdose is SI
constexpr std::string_view kSupported = ".nii, .nii.gz, .nrrd, .seg.nrrd, .mha, .mhd";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}
bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
bool supported_extension(const std::string& path) {
  const std::string p = lower(path);
  for (std::string_view e : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd"})
    if (ends_with(p, e)) return true;
  return false;
}

void check_exists(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: file not found", path));
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: not a regular file", path));
}

/// ITK (through niftilib) silently replaces a zero or NaN NIfTI pixdim by 1 mm, and reads an NRRD
/// "spacings: nan" as 1 mm. Inspect those headers directly so that such a file is an InputError rather
/// than a subject of the wrong size.
void check_header_spacing(const std::string& path) {
  const std::string p = lower(path);
  auto bad = [&](const std::string& field, double v) {
    throw InputError(fmt::format("{}: voxel spacing {} = {} is not a positive finite number (mm)", path, field, v));
  };
  if (ends_with(p, ".nii") || ends_with(p, ".nii.gz")) {
    gzFile f = gzopen(path.c_str(), "rb");  // reads plain files too
    if (!f) return;
    unsigned char h[348];
    const int n = gzread(f, h, sizeof h);
    gzclose(f);
    if (n != int(sizeof h)) return;  // too short: ITK reports it
    std::int32_t size;
    std::memcpy(&size, h, 4);
    const bool swap = size != 348;
    if (swap && __builtin_bswap32(std::uint32_t(size)) != 348) return;  // NIfTI-2 or not NIfTI-1
    std::int16_t dim0;
    std::memcpy(&dim0, h + 40, 2);
    if (swap) dim0 = std::int16_t(__builtin_bswap16(std::uint16_t(dim0)));
    for (int i = 1; i <= std::min<int>(dim0, 3); ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, h + 76 + 4 * i, 4);
      if (swap) bits = __builtin_bswap32(bits);
      float v;
      std::memcpy(&v, &bits, 4);
      if (!(std::isfinite(v) && v > 0)) bad(fmt::format("pixdim[{}]", i), v);
    }
  } else if (ends_with(p, ".nrrd") || ends_with(p, ".nhdr")) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    for (int lines = 0; lines < 4096 && std::getline(in, line); ++lines) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) break;  // end of the header
      if (line.rfind("spacings:", 0) != 0) continue;
      std::istringstream fields(line.substr(9));
      std::string tok;
      while (fields >> tok) {
        double v = std::nan("");
        try {
          v = std::stod(tok);
        } catch (const std::exception&) {
        }
        if (!(std::isfinite(v) && v > 0)) bad("\"spacings\" " + tok, v);
      }
    }
  }
}

/// The first line of an ITK exception (its full text repeats file/line of ITK's own source).
std::string itk_reason(const itk::ExceptionObject& e) {
  std::string d = e.GetDescription();
  while (!d.empty() && (d.back() == '\n' || d.back() == ' ')) d.pop_back();
  return d.empty() ? std::string(e.what()) : d;
}

/// Open the file's ImageIO and read its header; validates everything geometric.
/// Returns the header geometry in lungdose units (metres, row-major direction).
itk::ImageIOBase::Pointer open_image(const std::string& path, ImageGeometry& g) {
  check_exists(path);
  check_header_spacing(path);
  itk::ImageIOBase::Pointer io;
  try {
    io = itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::CommonEnums::IOFileMode::ReadMode);
  } catch (const itk::ExceptionObject& e) {
    throw InputError(fmt::format("{}: unreadable image: {}", path, itk_reason(e)));
  }
  if (!io)
    throw InputError(fmt::format("{}: unreadable image (corrupt, or not a supported format: {})", path, kSupported));
  try {
    io->SetFileName(path);
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    throw InputError(fmt::format("{}: unreadable image header: {}", path, itk_reason(e)));
  }
  const unsigned nd = io->GetNumberOfDimensions();
  if (nd != 3) throw InputError(fmt::format("{}: image is {}-D; a 3-D image is required", path, nd));
  if (io->GetNumberOfComponents() != 1)
    throw InputError(fmt::format("{}: image has {} components per voxel; a scalar image is required", path,
                                 io->GetNumberOfComponents()));
  for (unsigned a = 0; a < 3; ++a) {
    const auto n = io->GetDimensions(a);
    if (n < 1 || n > std::size_t(1) << 30)
      throw InputError(fmt::format("{}: bad image size {} along axis {}", path, n, a));
    g.size[a] = int(n);
    const double s = io->GetSpacing(a);
    if (!(std::isfinite(s) && s > 0))
      throw InputError(
          fmt::format("{}: voxel spacing {} mm along axis {} is not a positive finite number", path, s, a));
    g.spacing[a] = s * kMillimetre;
    const double o = io->GetOrigin(a);
    if (!std::isfinite(o)) throw InputError(fmt::format("{}: origin {} mm along axis {} is not finite", path, o, a));
    g.origin[a] = o * kMillimetre;
    const auto col = io->GetDirection(a);  // direction cosines of axis a = column a
    for (unsigned r = 0; r < 3; ++r) {
      const double v = r < col.size() ? col[r] : 0.0;
      if (!std::isfinite(v)) throw InputError(fmt::format("{}: direction cosine is not finite", path));
      g.direction[r * 3 + a] = v;
    }
  }
  const auto& m = g.direction;
  const double det =
      m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
  if (!(std::abs(det) > 1e-6)) throw InputError(fmt::format("{}: direction matrix is singular (det = {})", path, det));
  return io;
}

template <class Pixel>
typename itk::Image<Pixel, 3>::Pointer read_pixels(const std::string& path, itk::ImageIOBase* io) {
  using Image = itk::Image<Pixel, 3>;
  auto reader = itk::ImageFileReader<Image>::New();
  reader->SetFileName(path);
  reader->SetImageIO(io);
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    throw InputError(fmt::format("{}: unreadable image data: {}", path, itk_reason(e)));
  } catch (const std::bad_alloc&) {
    throw InputError(fmt::format("{}: image too large for memory", path));
  }
  return reader->GetOutput();
}

template <class Pixel>
void write_image(const std::string& path, const ImageGeometry& grid, const Pixel* data, std::size_t n) {
  LD_ASSERT(n == grid.voxel_count(), "buffer has {} voxels, grid {}", n, grid.voxel_count());
  if (!supported_extension(path))
    throw InputError(fmt::format("{}: unsupported image file extension (supported: {})", path, kSupported));
  using Image = itk::Image<Pixel, 3>;
  auto img = Image::New();
  typename Image::RegionType region;
  typename Image::SpacingType spacing;
  typename Image::PointType origin;
  typename Image::DirectionType dir;
  for (unsigned a = 0; a < 3; ++a) {
    region.SetIndex(a, 0);
    region.SetSize(a, std::size_t(grid.size[a]));
    spacing[a] = grid.spacing[a] / kMillimetre;
    origin[a] = grid.origin[a] / kMillimetre;
    for (unsigned c = 0; c < 3; ++c) dir(a, c) = grid.direction[a * 3 + c];
  }
  img->SetRegions(region);
  img->SetSpacing(spacing);
  img->SetOrigin(origin);
  img->SetDirection(dir);
  img->Allocate();
  // ITK's buffer order (i fastest, then j, then k) equals ImageGeometry::index.
  if (n) std::memcpy(img->GetBufferPointer(), data, n * sizeof(Pixel));

  const fs::path final_path(path);
  const bool two_files = ends_with(lower(path), ".mhd") || ends_with(lower(path), ".nhdr");
  // Single-file formats: write a temporary file with the same extension, then rename. Header + data
  // formats (.mhd/.nhdr): the header names its data file, so write both under their final names in a
  // temporary directory and move the data file first, the header last.
  const fs::path temp = two_files ? fs::path(temp_path_for(final_path).string() + ".d") / final_path.filename()
                                  : temp_path_for(final_path);
  std::error_code ec;
  if (two_files) {
    fs::create_directory(temp.parent_path(), ec);
    if (ec) throw InputError(fmt::format("{}: cannot write file: {}", path, ec.message()));
  }
  auto cleanup = [&] {
    std::error_code e2;
    if (two_files)
      fs::remove_all(temp.parent_path(), e2);
    else
      fs::remove(temp, e2);
  };
  try {
    auto writer = itk::ImageFileWriter<Image>::New();
    writer->SetFileName(temp.string());
    writer->SetInput(img);
    writer->SetUseCompression(true);
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    cleanup();
    throw InputError(fmt::format("{}: cannot write image: {}", path, itk_reason(e)));
  }
  if (!two_files) {
    commit_temp_file(temp, final_path);
    return;
  }
  try {
    for (const auto& entry : fs::directory_iterator(temp.parent_path()))
      if (entry.path().filename() != final_path.filename())
        commit_temp_file(entry.path(), final_path.parent_path() / entry.path().filename());
    commit_temp_file(temp, final_path);
  } catch (...) {
    cleanup();
    throw;
  }
  cleanup();
}

std::string geometry_text(const Vec3& v, double scale) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", v.x * scale, v.y * scale, v.z * scale);
}

}  // namespace

std::map<std::string, int> default_label_map() {
  std::map<std::string, int> m;
  for (int l = 0; l < kLobeCount; ++l) m[std::string(kLobeNames[l])] = kTotalSegmentatorLobeLabels[l];
  return m;
}

LabelImage read_label_image(const std::string& path, const std::map<std::string, int>& label_map) {
  // Resolve the map: lobes absent from label_map keep the TotalSegmentator default.
  std::map<std::string, int> map = default_label_map();
  for (const auto& [name, value] : label_map) {
    if (!lobe_from_name(name))
      throw InputError(
          fmt::format("{}: label map names unknown lobe \"{}\" (valid: RUL, RML, RLL, LUL, LLL)", path, name));
    if (value < 1 || value > 65535)
      throw InputError(fmt::format("{}: label value {} for {} is outside [1, 65535]", path, value, name));
    map[name] = value;
  }
  std::array<int, 5> value_of{};
  for (int l = 0; l < kLobeCount; ++l) {
    value_of[l] = map.at(std::string(kLobeNames[l]));
    for (int m = 0; m < l; ++m)
      if (value_of[m] == value_of[l])
        throw InputError(
            fmt::format("{}: lobes {} and {} share label value {}", path, kLobeNames[m], kLobeNames[l], value_of[l]));
  }

  LabelImage out;
  auto io = open_image(path, out.geometry);
  std::array<std::size_t, 5> count{};
  // Map image values to lobe codes; any other value (including negative ones) -> 0.
  auto map_labels = [&](const auto* buf) {
    const std::size_t n = out.geometry.voxel_count();
    out.labels.assign(n, 0);
    for (std::size_t v = 0; v < n; ++v) {
      const std::int64_t x = std::int64_t(buf[v]);
      if (x <= 0) continue;
      for (int l = 0; l < kLobeCount; ++l)
        if (x == value_of[l]) {
          out.labels[v] = std::uint8_t(l + 1);
          ++count[l];
          break;
        }
    }
  };
  // 8-bit images (TotalSegmentator, Slicer) are read as they are; others as 32-bit integers.
  if (io->GetComponentType() == itk::IOComponentEnum::UCHAR)
    map_labels(read_pixels<std::uint8_t>(path, io.GetPointer())->GetBufferPointer());
  else
    map_labels(read_pixels<std::int32_t>(path, io.GetPointer())->GetBufferPointer());
  std::string missing;
  for (int l = 0; l < kLobeCount; ++l)
    if (count[l] == 0)
      missing += fmt::format("{}{} (label {})", missing.empty() ? "" : ", ", kLobeNames[l], value_of[l]);
  if (!missing.empty())
    throw InputError(
        fmt::format("{}: no voxels for lobe {}; set subject.label_map to this image's lobe labels", path, missing));
  return out;
}

std::vector<float> read_scalar_image_on_grid(const std::string& path, const ImageGeometry& grid) {
  ImageGeometry g;
  auto io = open_image(path, g);
  if (g.size != grid.size)
    throw InputError(fmt::format("{}: image size {}x{}x{} differs from the label grid {}x{}x{}", path, g.size[0],
                                 g.size[1], g.size[2], grid.size[0], grid.size[1], grid.size[2]));
  const double min_spacing = std::min({grid.spacing.x, grid.spacing.y, grid.spacing.z});
  if (norm(g.origin - grid.origin) > 0.5 * min_spacing)
    throw InputError(
        fmt::format("{}: image origin {} mm differs from the label grid origin {} mm by more than half a voxel", path,
                    geometry_text(g.origin, 1e3), geometry_text(grid.origin, 1e3)));
  for (int a = 0; a < 3; ++a)
    if (std::abs(g.spacing[a] - grid.spacing[a]) * grid.size[a] > 0.5 * grid.spacing[a])
      throw InputError(fmt::format("{}: voxel spacing {} mm differs from the label grid spacing {} mm", path,
                                   geometry_text(g.spacing, 1e3), geometry_text(grid.spacing, 1e3)));
  for (int e = 0; e < 9; ++e)
    if (std::abs(g.direction[e] - grid.direction[e]) > 1e-3)
      throw InputError(fmt::format("{}: image direction (orientation) differs from the label grid's", path));
  auto img = read_pixels<float>(path, io.GetPointer());
  const float* buf = img->GetBufferPointer();
  return std::vector<float>(buf, buf + grid.voxel_count());
}

void write_label_image(const std::string& path, const ImageGeometry& grid, const std::vector<std::uint8_t>& labels) {
  write_image<std::uint8_t>(path, grid, labels.data(), labels.size());
}

void write_float_image(const std::string& path, const ImageGeometry& grid, const std::vector<float>& values) {
  write_image<float>(path, grid, values.data(), values.size());
}

}  // namespace lungdose::geometry
