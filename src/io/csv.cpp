#include "io/csv.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/error.hpp"

namespace lungdose::io {

namespace fs = std::filesystem;

std::string read_text_file(const fs::path& path, std::string_view what) {
  auto fail = [&](const std::string& reason) {
    return InputError(fmt::format("{}: cannot read {}: {}", path.string(), what, reason));
  };
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) throw fail("file not found");
  if (ec) throw fail(ec.message());
  if (fs::is_directory(st)) throw fail("it is a directory, not a file");
  if (!fs::is_regular_file(st)) throw fail("not a regular file");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw fail(errno ? std::strerror(errno) : "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw fail("read error");
  return ss.str();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string trim_field(std::string_view s) { return std::string(trim(s)); }

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.emplace_back(trim(cur));
  return out;
}

std::vector<CsvLine> csv_lines(std::string_view text, bool trailing_comments) {
  std::vector<CsvLine> out;
  std::size_t pos = 0;
  int number = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    if (trailing_comments) line = line.substr(0, line.find('#'));
    line = trim(line);
    if (line.empty() || line.front() == '#') continue;
    out.push_back({number, line, split_csv_line(line)});
  }
  return out;
}

bool parse_number(std::string_view s, double& value) {
  if (s.empty()) return false;
  if (s.size() > 1 && s.front() == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), value);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(value);
}

}  // namespace lungdose::io
