#pragma once
/// Base64 (RFC 4648, standard alphabet, '=' padding) as VTK XML files use it for inline and appended
/// binary data. One encoder (the VTK writer) and one decoder (the VTK reader) for the whole project.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lungdose::io {

/// Base64 text of n bytes, padded with '=' to a multiple of 4 characters.
std::string base64_encode(const void* data, std::size_t n);

/// Streaming base64 decoder. Whitespace is skipped. A quantum padded with '=' ends early and decoding
/// continues with the next quantum, so consecutive padded blocks (VTK encodes an array's header and
/// its data as two separate blocks) decode as one byte stream.
class Base64Reader {
 public:
  explicit Base64Reader(std::string_view text) : text_(text) {}
  /// Appends up to n decoded bytes to out; returns how many (fewer than n only at the end of the text).
  /// @throws InputError for a character outside the alphabet or a misplaced '=' (message without a file
  ///         name: the caller adds it).
  std::size_t read(std::size_t n, std::vector<std::uint8_t>& out);
  /// Upper bound on the bytes still to come [bytes].
  std::size_t remaining_bound() const { return (text_.size() - pos_) / 4 * 3 + 3; }

 private:
  bool next_quantum();  // fills pending_; false at the end of the text
  std::string_view text_;
  std::size_t pos_ = 0;
  std::uint8_t pending_[3] = {0, 0, 0};
  int pending_count_ = 0, pending_used_ = 0;
};

/// All bytes of a base64 text. @throws InputError as Base64Reader::read.
std::vector<std::uint8_t> base64_decode(std::string_view text);

}  // namespace lungdose::io
