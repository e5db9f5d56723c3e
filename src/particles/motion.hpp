#pragma once
/// Equation of motion of a point particle in an airway (Crowe et al. 1998; Finlay 2001; docs/MODEL_particles.md section 2):
///   dv/dt = (u - v) / tau_e + a,   dx/dt = v,
/// with tau_e = tau / f(Re_p) (Stokes drag with slip and the Schiller-Naumann factor) and the body
/// acceleration a = g (1 - rho_f / rho_p) (gravity with buoyancy). Brownian motion adds the
/// Ornstein-Uhlenbeck forcing of the Langevin equation (Chandrasekhar 1943, Rev Mod Phys 15:1):
/// velocity variance k_B T / m at equilibrium, D = (k_B T / m) tau.
///
/// Two integrators over a step dt with the air velocity u held constant:
///  - exponential (exact for constant u and a; stable for any dt / tau):
///      v(dt) = w + (v0 - w) e,  x(dt) = x0 + w dt + (v0 - w) tau_e (1 - e),  w = u + tau_e a,  e = exp(-dt/tau_e);
///    its Brownian increments are the exact joint Gaussian of (x, v) over dt;
///  - forward Euler: v1 = v0 + dt ((u - v0)/tau_e + a), x1 = x0 + dt v0 (reference; needs dt < 2 tau_e),
///    Brownian velocity kicks sqrt(2 k_B T dt / (m tau_e)) xi (Euler-Maruyama).
/// Poiseuille velocity of an airway of radius R and mean speed U at distance r from the axis:
///   u(r) = 2 U (1 - r^2 / R^2).
#include <cmath>

namespace lungdose::particles {

/// Position and velocity along one coordinate.
struct Axis1 {
  double x = 0;  ///< position [m]
  double v = 0;  ///< velocity [m/s]
};

/// Deterministic factors of the exponential update for a step h = dt / tau_e.
struct ExpFactors {
  double e = 1;         ///< exp(-h)
  double one_minus = 0; ///< 1 - exp(-h), accurate for small h
};
inline ExpFactors exp_factors(double dt, double tau) {
  const double h = dt / tau;
  const double om = -std::expm1(-h);
  return {1.0 - om, om};
}

/// Exact update of one coordinate for constant air velocity u and body acceleration a.
inline Axis1 exponential_update(Axis1 s, double u, double a, double tau, double dt, const ExpFactors& f) {
  const double w = u + tau * a;  // velocity the particle relaxes to
  return {s.x + w * dt + (s.v - w) * tau * f.one_minus, w + (s.v - w) * f.e};
}
inline Axis1 exponential_update(Axis1 s, double u, double a, double tau, double dt) {
  return exponential_update(s, u, a, tau, dt, exp_factors(dt, tau));
}

/// Forward Euler update of one coordinate.
inline Axis1 euler_update(Axis1 s, double u, double a, double tau, double dt) {
  return {s.x + dt * s.v, s.v + dt * ((u - s.v) / tau + a)};
}

/// Poiseuille axial air velocity u(r) = 2 U (1 - r^2/R^2) at squared distance r2 from the axis [m/s].
inline double poiseuille_velocity(double mean_speed, double r2, double radius2) {
  const double q = 1.0 - r2 / radius2;
  return 2.0 * mean_speed * (q > 0 ? q : 0.0);
}

/// Covariance of the Brownian part of (x, v) over a step of the exact (Ornstein-Uhlenbeck) update, per
/// coordinate, for velocity variance sigma2 = k_B T / m [m^2/s^2] and relaxation time tau [s].
struct BrownianCovariance {
  double var_x = 0;   ///< [m^2]; -> 2 D dt for dt >> tau
  double cov_xv = 0;  ///< [m^2/s]
  double var_v = 0;   ///< [m^2/s^2]
};
inline BrownianCovariance brownian_covariance(double sigma2, double tau, double dt) {
  const double h = dt / tau;
  const double em = std::expm1(-h);  // e - 1
  // g(h) = 2h - 3 + 4 e^-h - e^-2h, cancellation-free for small h by its series 2h^3/3 - h^4/2 + 7h^5/30.
  const double g = h < 1e-3 ? h * h * h * (2.0 / 3.0 - h * (0.5 - h * 7.0 / 30.0)) : 2.0 * (h + em) - em * em;
  BrownianCovariance c;
  c.var_x = sigma2 * tau * tau * g;
  c.cov_xv = sigma2 * tau * em * em;
  c.var_v = -sigma2 * std::expm1(-2.0 * h);
  return c;
}

/// Factor the covariance: increments (dx, dv) = (a xi1, b xi1 + c xi2) with independent standard normals.
struct BrownianFactors {
  double a = 0, b = 0, c = 0;
};
inline BrownianFactors brownian_factors(const BrownianCovariance& k) {
  BrownianFactors f;
  if (k.var_x <= 0) {
    f.c = std::sqrt(k.var_v > 0 ? k.var_v : 0.0);
    return f;
  }
  f.a = std::sqrt(k.var_x);
  f.b = k.cov_xv / f.a;
  const double rest = k.var_v - f.b * f.b;
  f.c = rest > 0 ? std::sqrt(rest) : 0.0;
  return f;
}

/// Probability that a Brownian path between two points inside a wall touched it, for distances h0, h1
/// >= 0 from the wall at the two ends and variance var of the displacement normal to the wall: the
/// Brownian-bridge crossing probability exp(-2 h0 h1 / var) (flat-wall approximation).
inline double bridge_hit_probability(double h0, double h1, double var) {
  if (var <= 0) return 0.0;
  return std::exp(-2.0 * h0 * h1 / var);
}

}  // namespace lungdose::particles
