#include "particles/acinus.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/option_spec.hpp"
#include "core/units.hpp"

namespace lungdose::particles {

namespace {
constexpr double kBesselZeroSquared = 5.783185962946784;  // j_0,1^2, absorbing cylinder
constexpr double kPiSquared = units::kPi * units::kPi;    // absorbing sphere

double total_volume(const std::vector<double>& inner, double length, double depth) {
  double v = 0;
  for (std::size_t k = 0; k < inner.size(); ++k) {
    const double r = inner[k] + depth;
    v += std::ldexp(units::kPi * r * r * length, int(k));
  }
  return v;
}
}  // namespace

AcinarModel::AcinarModel(const AcinarOptions& o) : reference_volume_(o.reference_volume) {
  acinar_option_keys().validate(o, "acinus");
  const int g = o.generations;
  duct_length_ = o.path_length / g;
  inner_radius_.resize(g);
  for (int k = 0; k < g; ++k) {
    const double f = g == 1 ? 0.0 : double(k) / double(g - 1);
    inner_radius_[k] = 0.5 * (o.duct_diameter_entry + f * (o.duct_diameter_end - o.duct_diameter_entry));
  }
  const double lumen = total_volume(inner_radius_, duct_length_, 0.0);
  LD_CHECK_INPUT(lumen < o.reference_volume,
                 "the acinar duct lumens ({:.1f} mm3) exceed the acinus volume particles.acinus.reference_volume_mm3 = {:.1f} mm3: "
                 "shorten the path or narrow the ducts",
                 lumen / units::kCubicMillimetre, o.reference_volume / units::kCubicMillimetre);
  // Alveolar sleeve depth h: the generations fill the acinus (monotone in h: bisection).
  double lo = 0, hi = 1e-2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (total_volume(inner_radius_, duct_length_, mid) > o.reference_volume ? hi : lo) = mid;
  }
  alveolar_depth_ = 0.5 * (lo + hi);
  alveolus_radius_ = std::cbrt(3.0 * o.alveolus_volume / (4.0 * units::kPi));

  cumulative_.resize(g);
  sedimentation_.resize(g);
  diffusion_.resize(g);
  double acc = 0;
  for (int k = 0; k < g; ++k) {
    const double r = inner_radius_[k], ro = r + alveolar_depth_;
    acc += std::ldexp(units::kPi * ro * ro * duct_length_, k);
    cumulative_[k] = acc / o.reference_volume;
    const double alveolar_fraction = 1.0 - (r / ro) * (r / ro);
    sedimentation_[k] = alveolar_fraction * 3.0 / (4.0 * alveolus_radius_) + (1.0 - alveolar_fraction) / (2.0 * r);
    diffusion_[k] = alveolar_fraction * kPiSquared / (alveolus_radius_ * alveolus_radius_) +
                    (1.0 - alveolar_fraction) * kBesselZeroSquared / (r * r);
  }
  cumulative_.back() = 1.0;
}

int AcinarModel::generation_at(double chi) const {
  const int g = generations();
  for (int k = 0; k < g - 1; ++k)
    if (chi < cumulative_[k]) return k;
  return g - 1;
}

double AcinarModel::path_fraction(double chi) const {
  const int k = generation_at(chi);
  const double lo = k == 0 ? 0.0 : cumulative_[k - 1];
  const double hi = cumulative_[k];
  const double f = hi > lo ? (chi - lo) / (hi - lo) : 0.0;
  return (k + std::fmin(std::fmax(f, 0.0), 1.0)) / generations();
}

}  // namespace lungdose::particles
