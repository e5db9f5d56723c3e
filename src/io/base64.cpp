#include "io/base64.hpp"

#include <algorithm>
#include <array>

#include "core/error.hpp"

namespace lungdose::io {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<std::int8_t, 256> make_table() {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t) v = -1;
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = std::int8_t(i);
  return t;
}
constexpr auto kTable = make_table();

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

}  // namespace

std::string base64_encode(const void* data, std::size_t n) {
  const auto* d = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (unsigned(d[i]) << 16) | (unsigned(d[i + 1]) << 8) | d[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < n) {
    const bool two = i + 1 < n;
    const unsigned v = (unsigned(d[i]) << 16) | (two ? unsigned(d[i + 1]) << 8 : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

bool Base64Reader::next_quantum() {
  char q[4];
  int k = 0;
  std::size_t start = pos_;
  while (k < 4 && pos_ < text_.size()) {
    const char c = text_[pos_++];
    if (is_space(c)) continue;
    if (k == 0) start = pos_ - 1;
    q[k++] = c;
  }
  if (k == 0) return false;
  int pads = 0;
  unsigned v = 0;
  for (int i = 0; i < k; ++i) {
    if (q[i] == '=') {
      ++pads;
      continue;
    }
    const int x = kTable[static_cast<unsigned char>(q[i])];
    LD_CHECK_INPUT(x >= 0, "invalid base64 character '{}' (code {}) at character {}", q[i],
                   int(static_cast<unsigned char>(q[i])), start + std::size_t(i));
    LD_CHECK_INPUT(pads == 0, "invalid base64: '=' inside a quantum at character {}", start + std::size_t(i));
    v |= unsigned(x) << (6 * (3 - i));
  }
  const int chars = k - pads;  // significant characters in this quantum
  LD_CHECK_INPUT(chars >= 2, "invalid base64: a quantum of {} character(s) at character {} (the text is cut short)",
                 chars, start);
  pending_[0] = std::uint8_t(v >> 16);
  pending_[1] = std::uint8_t(v >> 8);
  pending_[2] = std::uint8_t(v);
  pending_count_ = chars - 1;  // 2 -> 1 byte, 3 -> 2 bytes, 4 -> 3 bytes
  pending_used_ = 0;
  return true;
}

std::size_t Base64Reader::read(std::size_t n, std::vector<std::uint8_t>& out) {
  std::size_t got = 0;
  out.reserve(out.size() + std::min(n, remaining_bound() + 3));
  while (got < n) {
    if (pending_used_ == pending_count_) {
      // Fast path: whole quanta of four alphabet characters, decoded straight into out.
      while (got + 3 <= n && pos_ + 4 <= text_.size()) {
        const int a = kTable[static_cast<unsigned char>(text_[pos_])],
                  b = kTable[static_cast<unsigned char>(text_[pos_ + 1])],
                  c = kTable[static_cast<unsigned char>(text_[pos_ + 2])],
                  d = kTable[static_cast<unsigned char>(text_[pos_ + 3])];
        if ((a | b | c | d) < 0) break;  // whitespace, padding or a bad character: the careful path
        const unsigned v = (unsigned(a) << 18) | (unsigned(b) << 12) | (unsigned(c) << 6) | unsigned(d);
        out.push_back(std::uint8_t(v >> 16));
        out.push_back(std::uint8_t(v >> 8));
        out.push_back(std::uint8_t(v));
        pos_ += 4;
        got += 3;
      }
      if (got == n || !next_quantum()) break;
    }
    while (got < n && pending_used_ < pending_count_) out.push_back(pending_[pending_used_++]), ++got;
  }
  return got;
}

std::vector<std::uint8_t> base64_decode(std::string_view text) {
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  Base64Reader r(text);
  r.read(text.size(), out);
  return out;
}

}  // namespace lungdose::io
