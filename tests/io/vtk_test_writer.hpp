#pragma once
// A VTK XML writer for tests that lays data out in every way VTK itself does (VTK File Formats,
// "XML File Formats"): ascii, inline base64 ("binary"), appended raw and appended base64; UInt32 or
// UInt64 block headers; no compression or vtkZLibDataCompressor with the multi-block header
// [number of blocks, block size, last block size, compressed size of each block]; base64 header and data
// encoded as one block or as two (VTK's own writer encodes them separately).
#include <fmt/format.h>
#include <zlib.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "io/base64.hpp"
#include "io/vtk_xml_reader.hpp"

namespace lungdose::testing {

struct VtkWriteStyle {
  enum class Format { Ascii, Binary, AppendedRaw, AppendedBase64 };
  Format format = Format::Binary;
  bool header64 = false;        ///< header_type UInt64 (else UInt32, and no header_type attribute: VTK's default)
  bool zlib = false;            ///< compressor="vtkZLibDataCompressor"
  std::size_t block_size = 64;  ///< uncompressed bytes per compressed block (small: many blocks, a partial last one)
  bool separate = true;         ///< base64: header and data as two blocks (VTK) rather than one
};

inline const char* format_name(VtkWriteStyle::Format f) {
  switch (f) {
    case VtkWriteStyle::Format::Ascii:
      return "ascii";
    case VtkWriteStyle::Format::Binary:
      return "binary";
    case VtkWriteStyle::Format::AppendedRaw:
      return "appended-raw";
    case VtkWriteStyle::Format::AppendedBase64:
      return "appended-base64";
  }
  return "?";
}

struct TestArray {
  std::string name;
  int components = 1;
  io::VtkArray::Values values;
};

class VtkTestWriter {
 public:
  explicit VtkTestWriter(VtkWriteStyle s) : s_(s) {}

  /// One <DataArray> element; appended data go to the file's <AppendedData> block.
  std::string data_array(const TestArray& a) {
    return std::visit([&](const auto& v) { return array_of(a.name, a.components, v); }, a.values);
  }

  /// The whole file: the VTKFile element around `body`, then the appended block if any.
  std::string file(const std::string& type, const std::string& body) const {
    std::string x =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"" + type + "\" version=\"1.0\" byte_order=\"LittleEndian\"";
    if (s_.header64) x += " header_type=\"UInt64\"";
    if (s_.zlib) x += " compressor=\"vtkZLibDataCompressor\"";
    x += ">\n" + body;
    if (appended()) {
      x += std::string("  <AppendedData encoding=\"") +
           (s_.format == VtkWriteStyle::Format::AppendedRaw ? "raw" : "base64") + "\">\n   _";
      x += appended_;
      x += "\n  </AppendedData>\n";
    }
    return x + "</VTKFile>\n";
  }

 private:
  bool appended() const {
    return s_.format == VtkWriteStyle::Format::AppendedRaw || s_.format == VtkWriteStyle::Format::AppendedBase64;
  }

  void put_header(std::vector<std::uint8_t>& h, std::uint64_t v) const {
    for (std::size_t i = 0; i < (s_.header64 ? 8u : 4u); ++i) h.push_back(std::uint8_t(v >> (8 * i)));
  }

  /// Header and data bytes of one array block.
  void block(const std::uint8_t* raw, std::size_t n, std::vector<std::uint8_t>& head,
             std::vector<std::uint8_t>& data) const {
    if (!s_.zlib) {
      put_header(head, n);
      data.assign(raw, raw + n);
      return;
    }
    const std::size_t bs = s_.block_size, nb = (n + bs - 1) / bs;
    put_header(head, nb);
    put_header(head, bs);
    put_header(head, n % bs);
    std::vector<std::uint64_t> sizes;
    for (std::size_t b = 0; b < nb; ++b) {
      const std::size_t len = std::min(bs, n - b * bs);
      uLongf out = compressBound(uLong(len));
      std::vector<std::uint8_t> c(out);
      if (compress2(c.data(), &out, raw + b * bs, uLong(len), 6) != Z_OK) throw std::runtime_error("compress2");
      data.insert(data.end(), c.begin(), c.begin() + std::ptrdiff_t(out));
      sizes.push_back(out);
    }
    for (auto sz : sizes) put_header(head, sz);
  }

  std::string base64(const std::vector<std::uint8_t>& head, const std::vector<std::uint8_t>& data) const {
    if (s_.separate) return io::base64_encode(head.data(), head.size()) + io::base64_encode(data.data(), data.size());
    std::vector<std::uint8_t> all(head);
    all.insert(all.end(), data.begin(), data.end());
    return io::base64_encode(all.data(), all.size());
  }

  template <class T>
  std::string array_of(const std::string& name, int comps, const std::vector<T>& v) {
    std::string el = fmt::format("      <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"{}\"",
                                 io::VtkArray{"", 1, std::vector<T>()}.type_name(), name, comps,
                                 s_.format == VtkWriteStyle::Format::Ascii    ? "ascii"
                                 : s_.format == VtkWriteStyle::Format::Binary ? "binary"
                                                                              : "appended");
    if (s_.format == VtkWriteStyle::Format::Ascii) {
      el += ">\n        ";
      for (const auto& x : v) {
        if constexpr (sizeof(T) == 1)
          el += fmt::format("{} ", int(x));
        else
          el += fmt::format("{} ", x);
      }
      return el + "\n      </DataArray>\n";
    }
    std::vector<std::uint8_t> head, data;
    block(reinterpret_cast<const std::uint8_t*>(v.data()), v.size() * sizeof(T), head, data);
    if (s_.format == VtkWriteStyle::Format::Binary)
      return el + ">\n        " + base64(head, data) + "\n      </DataArray>\n";
    el += fmt::format(" offset=\"{}\"/>\n", appended_.size());
    if (s_.format == VtkWriteStyle::Format::AppendedRaw) {
      appended_.append(reinterpret_cast<const char*>(head.data()), head.size());
      appended_.append(reinterpret_cast<const char*>(data.data()), data.size());
    } else {
      appended_ += base64(head, data);
    }
    return el;
  }

  VtkWriteStyle s_;
  std::string appended_;
};

}  // namespace lungdose::testing
