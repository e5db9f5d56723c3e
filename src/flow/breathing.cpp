// Breathing manoeuvres: prescribed trachea flow and its exact integral (see breathing.hpp).
#include "flow/breathing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/units.hpp"

namespace lungdose::flow {

using units::kPi;

double ramp_shape(double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  return 0.5 * (1.0 - std::cos(kPi * x));
}

double ramp_integral(double x) {
  if (x <= 0) return 0;
  if (x >= 1) return x - 0.5;
  return 0.5 * (x - std::sin(kPi * x) / kPi);
}

namespace {

// Envelope of a ramped constant phase of duration T with ramps r at both ends, and its integral.
double envelope(double tau, double T, double r) {
  if (tau <= 0 || tau >= T) return 0;
  if (r <= 0) return 1;
  if (tau < r) return ramp_shape(tau / r);
  if (tau > T - r) return ramp_shape((T - tau) / r);
  return 1;
}

double envelope_integral(double tau, double T, double r) {
  if (tau <= 0) return 0;
  if (tau >= T) tau = T;
  if (r <= 0) return tau;
  if (tau <= r) return r * ramp_integral(tau / r);
  if (tau <= T - r) return tau - 0.5 * r;
  return (T - r) - r * ramp_integral((T - tau) / r);
}

}  // namespace

BreathingPattern::BreathingPattern(const BreathingOptions& options) : o_(options) {
  const auto& o = o_;
  std::vector<std::string> problems;
  if (!(o.number_of_breaths >= 1))
    problems.push_back(fmt::format("breathing.number_of_breaths = {}: must be >= 1", o.number_of_breaths));
  if (!(o.breaths_per_min > 0 && std::isfinite(o.breaths_per_min)))
    problems.push_back(fmt::format("breathing.breaths_per_min = {}: must be > 0 (1/min)", o.breaths_per_min));
  if (!(o.breath_hold >= 0 && std::isfinite(o.breath_hold)))
    problems.push_back(fmt::format("breathing.breath_hold_s = {}: must be >= 0 (s)", o.breath_hold));
  if (!problems.empty()) {
    std::string msg = "invalid breathing pattern:";
    for (auto& p : problems) msg += "\n  " + p;
    throw InputError(msg);
  }
  const int n = o.number_of_breaths;
  std::vector<double> one_breath_points;  // breakpoints within one breath
  std::vector<TimeWindow> one_breath_inhalations;

  switch (o.pattern) {
    case BreathingPatternKind::ConstantFlow: {
      LD_CHECK_INPUT(o.tidal_volume > 0, "breathing.tidal_volume_mL = {:g}: must be > 0 (mL)", o.tidal_volume / units::kMillilitre);
      LD_CHECK_INPUT(o.inhalation_flow > 0, "breathing.inhalation_flow_L_per_min = {:g}: must be > 0 (L/min)",
                     o.inhalation_flow / units::kLitrePerMinute);
      LD_CHECK_INPUT(o.exhalation_flow > 0, "breathing.exhalation_flow_mL_per_s = {:g}: must be > 0 (mL/s)",
                     o.exhalation_flow / units::kMillilitrePerSecond);
      LD_CHECK_INPUT(o.ramp >= 0, "breathing.ramp_s = {:g}: must be >= 0 (s)", o.ramp);
      const double plateau_in = o.tidal_volume / o.inhalation_flow;
      const double plateau_ex = o.tidal_volume / o.exhalation_flow;
      LD_CHECK_INPUT(plateau_in >= o.ramp,
                     "breathing.ramp_s = {:g} s: the two ramps overlap, since the inhalation lasts tidal volume / flow + ramp = "
                     "{:g} s < 2 ramps (shorten the ramps, lower breathing.inhalation_flow_L_per_min or raise breathing.tidal_volume_mL)",
                     o.ramp, plateau_in + o.ramp);
      LD_CHECK_INPUT(plateau_ex >= o.ramp,
                     "breathing.ramp_s = {:g} s: the two exhalation ramps overlap, since the exhalation lasts tidal volume / flow + ramp = "
                     "{:g} s < 2 ramps (lower breathing.exhalation_flow_mL_per_s or shorten the ramps)",
                     o.ramp, plateau_ex + o.ramp);
      t_in_ = plateau_in + o.ramp;
      t_hold_ = o.breath_hold;
      t_ex_ = plateau_ex + o.ramp;
      active_ = t_in_ + t_hold_ + t_ex_;
      period_ = active_;
      if (n > 1) {
        period_ = 60.0 / o.breaths_per_min;
        LD_CHECK_INPUT(period_ >= active_ * (1 - 1e-12),
                       "breathing.breaths_per_min = {:g}: one breath of this pattern lasts {:.4g} s (inhalation {:.4g} s, hold {:.4g} s, "
                       "exhalation {:.4g} s), longer than the period 60 / rate = {:.4g} s",
                       o.breaths_per_min, active_, t_in_, t_hold_, t_ex_, period_);
        period_ = std::max(period_, active_);
      }
      net_per_breath_ = 0;
      tidal_volume_ = o.tidal_volume;
      peak_flow_ = o.inhalation_flow;
      one_breath_points = {0, t_in_, t_in_ + t_hold_, active_};
      one_breath_inhalations = {{0, t_in_}};
      break;
    }
    case BreathingPatternKind::Sinusoidal: {
      LD_CHECK_INPUT(o.tidal_volume > 0, "breathing.tidal_volume_mL = {:g}: must be > 0 (mL)", o.tidal_volume / units::kMillilitre);
      const double T = 60.0 / o.breaths_per_min;
      t_in_ = 0.5 * T;
      t_hold_ = o.breath_hold;
      t_ex_ = 0.5 * T;
      active_ = t_in_ + t_hold_ + t_ex_;
      period_ = active_;
      net_per_breath_ = 0;
      tidal_volume_ = o.tidal_volume;
      peak_flow_ = kPi * o.tidal_volume / T;
      one_breath_points = {0, t_in_, t_in_ + t_hold_, active_};
      one_breath_inhalations = {{0, t_in_}};
      break;
    }
    case BreathingPatternKind::Table: {
      const auto& t = o.table_time;
      const auto& q = o.table_flow;
      const std::string src = o.table_file.empty() ? std::string("breathing table") : o.table_file;
      LD_CHECK_INPUT(t.size() == q.size(), "{}: {} times but {} flows", src, t.size(), q.size());
      LD_CHECK_INPUT(t.size() >= 2,
                     "breathing.table_file = \"{}\": a breathing table needs at least 2 rows (time_s, flow_mL_per_s), got {}",
                     o.table_file, t.size());
      LD_CHECK_INPUT(t[0] == 0, "{}: the first time must be 0 s, got {:g} s", src, t[0]);
      for (std::size_t i = 0; i < t.size(); ++i) {
        LD_CHECK_INPUT(std::isfinite(t[i]) && std::isfinite(q[i]), "{}: row {}: non-finite value", src, i + 1);
        if (i > 0)
          LD_CHECK_INPUT(t[i] > t[i - 1], "{}: time is not strictly increasing at row {}: {:g} s after {:g} s", src, i + 1, t[i],
                         t[i - 1]);
      }
      table_volume_.assign(t.size(), 0.0);
      for (std::size_t i = 1; i < t.size(); ++i)
        table_volume_[i] = table_volume_[i - 1] + 0.5 * (q[i] + q[i - 1]) * (t[i] - t[i - 1]);
      active_ = period_ = t.back();
      net_per_breath_ = table_volume_.back();
      // Sign changes of Q: inhalation windows are the maximal intervals with Q > 0.
      std::vector<double> crossings;
      bool inside = q[0] > 0;
      double start = 0;
      for (std::size_t i = 0; i + 1 < t.size(); ++i) {
        const bool next = q[i + 1] > 0;
        if (next != inside) {
          // Zero crossing within [t_i, t_i+1] (at t_i+1 when q[i+1] == 0 or q[i] == 0).
          double tc;
          if (q[i] == 0) tc = t[i];
          else if (q[i + 1] == 0) tc = t[i + 1];
          else tc = t[i] + (t[i + 1] - t[i]) * q[i] / (q[i] - q[i + 1]);
          crossings.push_back(tc);
          if (inside) one_breath_inhalations.push_back({start, tc});
          else start = tc;
          inside = next;
        }
      }
      if (inside) one_breath_inhalations.push_back({start, t.back()});
      LD_CHECK_INPUT(!one_breath_inhalations.empty(), "{}: the breathing table has no inhalation (no flow > 0)", src);
      tidal_volume_ = 0;
      peak_flow_ = 0;
      for (double v : table_volume_) tidal_volume_ = std::max(tidal_volume_, v);
      for (double x : q) peak_flow_ = std::max(peak_flow_, x);
      one_breath_points = {0, t.back()};
      for (double c : crossings) one_breath_points.push_back(c);
      t_in_ = one_breath_inhalations.front().end - one_breath_inhalations.front().start;
      t_hold_ = 0;
      t_ex_ = t.back() - one_breath_inhalations.front().end;
      break;
    }
  }
  duration_ = (n - 1) * period_ + active_;
  for (int k = 0; k < n; ++k) {
    const double t0 = k * period_;
    for (double p : one_breath_points) breakpoints_.push_back(t0 + p);
    if (k + 1 < n) breakpoints_.push_back(t0 + period_);
    for (const auto& w : one_breath_inhalations) inhalations_.push_back({t0 + w.start, t0 + w.end});
  }
  std::sort(breakpoints_.begin(), breakpoints_.end());
  // Drop duplicates (a zero breath hold, a pause of zero length) and tiny slivers from round-off.
  std::vector<double> unique;
  for (double b : breakpoints_)
    if (unique.empty() || b - unique.back() > 1e-9 * std::max(1.0, duration_)) unique.push_back(b);
  unique.back() = duration_;
  breakpoints_ = std::move(unique);
}

void BreathingPattern::locate(double t, int& breath, double& tau) const {
  if (t <= 0) {
    breath = 0;
    tau = 0;
    return;
  }
  const int n = o_.number_of_breaths;
  breath = std::min(n - 1, int(std::floor(t / period_)));
  tau = t - breath * period_;
  if (breath == n - 1 && tau > active_) tau = active_;
}

double BreathingPattern::flow_one(double tau) const {
  switch (o_.pattern) {
    case BreathingPatternKind::ConstantFlow:
      if (tau < t_in_) return o_.inhalation_flow * envelope(tau, t_in_, o_.ramp);
      if (tau < t_in_ + t_hold_) return 0;
      if (tau < active_) return -o_.exhalation_flow * envelope(tau - t_in_ - t_hold_, t_ex_, o_.ramp);
      return 0;
    case BreathingPatternKind::Sinusoidal: {
      const double amp = kPi * o_.tidal_volume / (2 * t_in_);
      if (tau < t_in_) return amp * std::sin(kPi * tau / t_in_);
      if (tau < t_in_ + t_hold_) return 0;
      if (tau < active_) return -amp * std::sin(kPi * (tau - t_in_ - t_hold_) / t_ex_);
      return 0;
    }
    case BreathingPatternKind::Table: {
      const auto& t = o_.table_time;
      const auto& q = o_.table_flow;
      if (tau >= t.back()) return q.back();
      const auto it = std::upper_bound(t.begin(), t.end(), tau);
      const std::size_t i = std::size_t(it - t.begin()) - 1;
      const double s = (tau - t[i]) / (t[i + 1] - t[i]);
      return q[i] + s * (q[i + 1] - q[i]);
    }
  }
  return 0;
}

double BreathingPattern::volume_one(double tau) const {
  switch (o_.pattern) {
    case BreathingPatternKind::ConstantFlow: {
      const double vin = o_.inhalation_flow * envelope_integral(tau, t_in_, o_.ramp);
      if (tau <= t_in_ + t_hold_) return vin;
      return vin - o_.exhalation_flow * envelope_integral(tau - t_in_ - t_hold_, t_ex_, o_.ramp);
    }
    case BreathingPatternKind::Sinusoidal: {
      const double v = o_.tidal_volume;
      if (tau <= t_in_) return 0.5 * v * (1 - std::cos(kPi * tau / t_in_));
      if (tau <= t_in_ + t_hold_) return v;
      const double x = std::min(tau - t_in_ - t_hold_, t_ex_);
      return v - 0.5 * v * (1 - std::cos(kPi * x / t_ex_));
    }
    case BreathingPatternKind::Table: {
      const auto& t = o_.table_time;
      const auto& q = o_.table_flow;
      if (tau >= t.back()) return table_volume_.back();
      const auto it = std::upper_bound(t.begin(), t.end(), tau);
      const std::size_t i = std::size_t(it - t.begin()) - 1;
      const double h = t[i + 1] - t[i], s = tau - t[i];
      return table_volume_[i] + q[i] * s + 0.5 * (q[i + 1] - q[i]) * s * s / h;
    }
  }
  return 0;
}

double BreathingPattern::flow(double t) const {
  if (t < 0 || t > duration_) return 0;
  int k;
  double tau;
  locate(t, k, tau);
  return flow_one(tau);
}

double BreathingPattern::volume(double t) const {
  int k;
  double tau;
  locate(std::min(t, duration_), k, tau);
  return k * net_per_breath_ + volume_one(tau);
}

}  // namespace lungdose::flow
