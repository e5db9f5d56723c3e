// Key tables (core/option_spec.hpp): units, ranges, defaults in the key's unit, validation, nesting.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "core/option_spec.hpp"

namespace lungdose::spec {
namespace {

enum class Shape { Round, Square };

struct Inner {
  double length = 2.5 * units::kMillimetre;
  bool operator==(const Inner&) const = default;
};

struct Demo {
  double volume = 600 * units::kMillilitre;
  double angle = 60 * units::kDegree;
  int count = 3;
  bool flag = true;
  std::string file;
  Shape shape = Shape::Square;
  Inner inner;
  double alias_target = 0;
};

Table<Inner> inner_table() {
  Table<Inner> t;
  t.real("demo.inner.length_mm", unit::mm, left_open(0, 10), &Inner::length, "A length");
  return t;
}

Table<Demo> demo_table() {
  Table<Demo> t;
  t.real("demo.volume_mL", unit::mL, left_open(0, 6000), &Demo::volume, "A volume");
  t.real("demo.angle_deg", unit::deg, closed(0, 90), &Demo::angle, "An angle");
  t.integer("demo.count", 1, 8, &Demo::count, "A count");
  t.boolean("demo.flag", &Demo::flag, "A switch");
  t.text("demo.file", &Demo::file, "A file");
  t.choice("demo.shape", {"round", "square"}, &Demo::shape, "A shape");
  t.include(inner_table(), &Demo::inner);
  Key<Demo> k;
  k.name = "demo.volume_L";
  k.unit = Unit{"L", "L", units::kLitre, "m3"};
  k.range = closed(0, 6);
  k.doc = "The volume in litres; 0 = not given";
  k.set = [](Demo& d, const Value& v) {
    if (std::get<double>(v) > 0) d.alias_target = std::get<double>(v) * units::kLitre;
  };
  t.write_only(std::move(k), 0.0);
  t.check("demo.count", [](const Demo& d, std::vector<std::string>& p) {
    if (d.count > 4 && !d.flag) p.push_back("demo.count: more than 4 needs demo.flag");
  });
  return t;
}

TEST(OptionSpec, DefaultsAreTheMembersInTheKeysUnit) {
  const auto t = demo_table();
  const Demo d;
  EXPECT_EQ(t.find("demo.volume_mL")->default_value(d), Value(600.0));
  EXPECT_EQ(t.find("demo.angle_deg")->default_value(d), Value(60.0));
  EXPECT_EQ(t.find("demo.count")->default_value(d), Value(std::int64_t(3)));
  EXPECT_EQ(t.find("demo.shape")->default_value(d), Value(std::string("square")));
  EXPECT_EQ(t.find("demo.inner.length_mm")->default_value(d), Value(2.5));
  EXPECT_EQ(t.find("demo.volume_L")->default_value(d), Value(0.0));
}

TEST(OptionSpec, ShortestDecimalInTheKeysUnitReadsBackBitwise) {
  EXPECT_EQ(detail::in_unit(13.8 * units::kCmH2O, units::kCmH2O), 13.8);
  EXPECT_EQ(detail::in_unit(0.0665 * units::kMicrometre, units::kMicrometre), 0.0665);
  // A value written in the key's unit (any decimal of up to 12 digits) reads back to the same SI
  // double; any other SI value (set in C++) comes within rounding.
  std::mt19937_64 g(5);
  std::uniform_int_distribution<std::int64_t> mantissa(1, 999999999999);
  std::uniform_int_distribution<int> exponent(-15, 6);
  std::uniform_real_distribution<double> u(-12, 4);
  for (double f : {units::kMillilitre, units::kLitrePerMinute, units::kDegree, units::kCmH2OSecondPerLitre, 1e-18}) {
    for (int i = 0; i < 1000; ++i) {
      const double d = std::stod(std::to_string(mantissa(g)) + "e" + std::to_string(exponent(g)));
      const double si = d * f;
      EXPECT_EQ(detail::in_unit(si, f) * f, si) << d << " with factor " << f;
      const double any = std::pow(10.0, u(g));
      EXPECT_NEAR(detail::in_unit(any, f) * f, any, 4e-16 * any) << any << " with factor " << f;
    }
  }
}

TEST(OptionSpec, RangesHonourOpenEndsAndRejectNan) {
  EXPECT_TRUE(closed(0, 1).contains(0));
  EXPECT_TRUE(closed(0, 1).contains(1));
  EXPECT_FALSE(left_open(0, 1).contains(0));
  EXPECT_TRUE(left_open(0, 1).contains(1));
  EXPECT_FALSE(right_open(-1, 0).contains(0));
  EXPECT_FALSE(closed(0, 1).contains(std::nan("")));
  EXPECT_FALSE(Range{}.contains(std::nan("")));
  EXPECT_TRUE(Range{}.contains(-1e308));
}

TEST(OptionSpec, ValidateNamesEveryKeyOutOfRangeInItsUnit) {
  const auto t = demo_table();
  EXPECT_TRUE(t.problems(Demo{}).empty());
  Demo d;
  d.volume = 7000 * units::kMillilitre;
  d.angle = std::nan("");
  d.count = 0;
  d.shape = Shape(7);
  d.inner.length = 0;
  const auto p = t.problems(d);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0], "demo.volume_mL = 7000: outside the valid range ((0, 6000], mL)");
  EXPECT_EQ(p[1], "demo.angle_deg = nan: outside the valid range ([0, 90], deg)");
  EXPECT_EQ(p[2], "demo.count = 0: outside the valid range ([1, 8])");
  EXPECT_EQ(p[3], "demo.shape = 7: not a valid choice (one of \"round\", \"square\")");
  EXPECT_EQ(p[4], "demo.inner.length_mm = 0: outside the valid range ((0, 10], mm)");
  try {
    t.validate(d, "demo");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("invalid demo options (5 problems):\n  demo.volume_mL = 7000", 0), 0u)
        << e.what();
  }
}

TEST(OptionSpec, ChecksAcrossKeysRunOnceEveryKeyIsInRange) {
  const auto t = demo_table();
  Demo d;
  d.count = 6;
  d.flag = false;
  EXPECT_EQ(t.problems(d), std::vector<std::string>{"demo.count: more than 4 needs demo.flag"});
  d.volume = -1;
  EXPECT_EQ(t.problems(d).size(), 1u);  // the range only
}

TEST(OptionSpec, SetConvertsToSiAndNestedKeysReachTheirMember) {
  const auto t = demo_table();
  Demo d;
  t.find("demo.volume_mL")->set(d, 1000.0);
  t.find("demo.shape")->set(d, std::string("round"));
  t.find("demo.inner.length_mm")->set(d, 4.0);
  t.find("demo.volume_L")->set(d, 2.0);
  EXPECT_EQ(d.volume, 1000 * units::kMillilitre);
  EXPECT_EQ(d.shape, Shape::Round);
  EXPECT_EQ(d.inner.length, 4 * units::kMillimetre);
  EXPECT_EQ(d.alias_target, 2 * units::kLitre);
  EXPECT_FALSE(t.find("demo.volume_L")->get);  // write-only: not validated, not reported in SI
}

TEST(OptionSpec, SiNamesReplaceTheUnitSuffix) {
  const auto t = demo_table();
  EXPECT_EQ(t.find("demo.volume_mL")->si_name(), "demo.volume_m3");
  EXPECT_EQ(t.find("demo.angle_deg")->si_name(), "demo.angle_rad");
  EXPECT_EQ(t.find("demo.count")->si_name(), "demo.count");
  Key<Demo> pct;
  pct.name = "x.fraction_RUL_pct";
  pct.unit = unit::percent;
  EXPECT_EQ(pct.si_name(), "x.fraction_RUL");
}

}  // namespace
}  // namespace lungdose::spec
