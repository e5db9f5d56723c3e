#include "core/option_spec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "core/error.hpp"

namespace lungdose::spec {

namespace detail {

double in_unit(double si, double factor) {
  if (factor == 1 || !std::isfinite(si)) return si / factor;
  // The value the user would write: the shortest decimal that the key's conversion maps back onto
  // exactly this SI value, so a default printed in the key's unit reads back bitwise.
  for (int digits = 1; digits <= 17; ++digits) {
    const double d = std::strtod(fmt::format("{:.{}g}", si / factor, digits).c_str(), nullptr);
    if (d * factor == si) return d;
  }
  return si / factor;
}

std::string number_text(double v) { return fmt::format("{}", v); }

}  // namespace detail

std::string range_text(Kind kind, const Range& r, std::int64_t int_lo, std::int64_t int_hi,
                       const std::vector<std::string>& choices) {
  switch (kind) {
    case Kind::Real: {
      const std::string lo = std::isinf(r.lo) ? "(-inf" : fmt::format("{}{}", r.lo_open ? "(" : "[", r.lo);
      const std::string hi = std::isinf(r.hi) ? "inf)" : fmt::format("{}{}", r.hi, r.hi_open ? ")" : "]");
      return fmt::format("{}, {}", lo, hi);
    }
    case Kind::Integer:
      return fmt::format("[{}, {}]", int_lo, int_hi);
    case Kind::Boolean:
      return "true or false";
    case Kind::String:
      return "text";
    case Kind::Choice: {
      std::string s = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + fmt::format("\"{}\"", choices[i]);
      return s;
    }
  }
  return "";
}

std::string value_text(const Value& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::string>) {
          // A TOML basic string: quotes, backslashes and control characters escaped.
          std::string out = "\"";
          for (const char ch : x) {
            const auto c = static_cast<unsigned char>(ch);
            if (c == '"' || c == '\\') out += {'\\', ch};
            else if (c == '\n') out += "\\n";
            else if (c == '\t') out += "\\t";
            else if (c < 0x20 || c == 0x7f) out += fmt::format("\\u{:04X}", unsigned(c));
            else out += ch;
          }
          return out + "\"";
        }
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, double>)
          return x == std::floor(x) && std::fabs(x) < 1e15 ? fmt::format("{:.1f}", x) : fmt::format("{}", x);
        else
          return fmt::format("{}", x);
      },
      v);
}

void throw_problems(const std::vector<std::string>& problems, std::string_view what) {
  if (problems.empty()) return;
  std::string msg = problems.size() == 1 ? fmt::format("invalid {} options:", what)
                                         : fmt::format("invalid {} options ({} problems):", what, problems.size());
  for (const auto& p : problems) msg += "\n  " + p;
  throw InputError(msg);
}

}  // namespace lungdose::spec
