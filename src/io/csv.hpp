#pragma once
/// Small helpers shared by the CSV readers and writers of src/io/ (input tables, reference fractions,
/// validation datasets): reading a whole input file with a message that names it and the reason,
/// splitting CSV lines (RFC 4180 quoting within the line), quoting fields for writing.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lungdose::io {

/// The whole content of an input file. Throws InputError "<path>: cannot read <what>: <reason>" when
/// it does not exist, is a directory or not a regular file, cannot be opened (strerror) or read.
/// @param what  what the file is, with its case key, e.g. "the size table (aerosol.size_table)"
std::string read_text_file(const std::filesystem::path& path, std::string_view what);

/// `s` without leading and trailing blanks (space, tab, CR).
std::string_view trim(std::string_view s);

/// `s` trimmed, as a string.
std::string trim_field(std::string_view s);

/// A field for writing: quoted (with doubled quotes) when it holds a comma, a quote or a line break.
std::string csv_field(std::string_view text);

/// The fields of one CSV line, trimmed; RFC 4180 double quotes within the line ("" is a quote).
std::vector<std::string> split_csv_line(std::string_view line);

/// One data line of a CSV text.
struct CsvLine {
  int number = 0;                    ///< 1-based line number in the text
  std::string_view text;             ///< the line, trimmed (and without its comment)
  std::vector<std::string> fields;   ///< split_csv_line(text)
};

/// The non-blank lines of a CSV text, in order. Lines whose first non-blank character is '#' are
/// skipped; with `trailing_comments`, a '#' anywhere ends the line's data too.
std::vector<CsvLine> csv_lines(std::string_view text, bool trailing_comments);

/// A whole field as a finite number (no blanks, no trailing characters).
bool parse_number(std::string_view field, double& value);

}  // namespace lungdose::io
