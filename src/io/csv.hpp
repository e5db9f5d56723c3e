#pragma once
/// Reading CSV text at the edges of the program (reference fractions, validation datasets): one line
/// split into fields, RFC 4180 quoting within the line ("a, b" and "" for a quote), fields trimmed of
/// blanks and carriage returns.
#include <string>
#include <string_view>
#include <vector>

namespace lungdose::io {

/// `s` without leading and trailing blanks, tabs and carriage returns.
std::string trim_field(std::string_view s);

/// The trimmed fields of one CSV line.
std::vector<std::string> split_csv_line(std::string_view line);

/// A field for writing: quoted (with doubled quotes) when it holds a comma, a quote or a line break.
std::string csv_field(std::string_view text);

}  // namespace lungdose::io
