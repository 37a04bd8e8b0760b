// SPH smoothing kernels in 1, 2 and 3 dimensions.
//
// Every kernel is written in terms of its support radius H (the paper's h) and q = r / H in
// [0, 1]: W(r) = sigma_D / H^D * f(q). The classical smoothing lengths are H/2 (cubic spline,
// Wendland C2) and H/3 (quintic spline); the constants sigma_D below normalise each kernel so
// that its integral over space is 1 (pinned by KernelTest.Normalisation).
#pragma once

#include "hybridsph/vec.hpp"

#include <cmath>
#include <cstddef>
#include <numbers>

namespace hybridsph {

enum class KernelKind { Cubic, Quintic, WendlandC2 };

inline const char* to_string(KernelKind k) {
  switch (k) {
    case KernelKind::Cubic:
      return "cubic";
    case KernelKind::Quintic:
      return "quintic";
    case KernelKind::WendlandC2:
      return "wendland_c2";
  }
  return "?";
}

template <int D>
class SmoothingKernel {
 public:
  SmoothingKernel(KernelKind kind, double support) : kind_(kind), H_(support) {
    inv_H_ = 1.0 / H_;
    norm_ = sigma(kind, D) * std::pow(inv_H_, D);
  }

  KernelKind kind() const { return kind_; }
  double support() const { return H_; }

  /// W(r) for a distance r >= 0.
  double W(double r) const { return norm_ * f(r * inv_H_); }

  /// dW/dr (<= 0) for a distance r >= 0.
  double dWdr(double r) const { return norm_ * inv_H_ * df(r * inv_H_); }

  /// grad_i W(x_i - x_j) for rij = x_i - x_j at distance r > 0.
  Vec<D> gradW(const Vec<D>& rij, double r) const { return (dWdr(r) / r) * rij; }

  /// w[k] = W(r_k) and g[k] = dW/dr(r_k) / r_k (0 at r = 0) for r_k = sqrt(r2[k]), k < n,
  /// with the kernel's switch outside the loop (the neighbour list's per-pair cache). The cubic
  /// spline is evaluated without branches (so the loop vectorises): equal to W() and dWdr() / r
  /// up to rounding.
  void values(const double* __restrict r2, double* __restrict w, double* __restrict g,
              std::size_t n) const {
    switch (kind_) {
      case KernelKind::Cubic:
        return values_of<KernelKind::Cubic>(r2, w, g, n);
      case KernelKind::Quintic:
        return values_of<KernelKind::Quintic>(r2, w, g, n);
      case KernelKind::WendlandC2:
        return values_of<KernelKind::WendlandC2>(r2, w, g, n);
    }
  }

  /// The normalisation constant sigma_D of f(q).
  static double sigma(KernelKind kind, int dim) {
    constexpr double pi = std::numbers::pi;
    switch (kind) {
      case KernelKind::Cubic:
        return dim == 1 ? 4.0 / 3.0 : dim == 2 ? 40.0 / (7.0 * pi) : 8.0 / pi;
      case KernelKind::Quintic:
        return dim == 1 ? 1.0 / 40.0 : dim == 2 ? 63.0 / (478.0 * pi) : 9.0 / (40.0 * pi);
      case KernelKind::WendlandC2:
        return dim == 1 ? 5.0 / 4.0 : dim == 2 ? 7.0 / pi : 21.0 / (2.0 * pi);
    }
    return 0.0;
  }

 private:
  // Shape f(q) and its derivative df/dq. The switch is on a loop-invariant value and is
  // perfectly predicted; the dimension, which changes the algebra, is a template parameter.
  template <KernelKind K>
  void values_of(const double* __restrict r2, double* __restrict w, double* __restrict g,
                 std::size_t n) const {
    if constexpr (K == KernelKind::Cubic) {
      // f = t^3 / 4 - u^3 and df/dq = 6 u^2 - 3/2 t^2 with s = 2q, t = max(2 - s, 0),
      // u = max(1 - s, 0): the two pieces of the spline in one expression (df/dq = 0 at q = 0).
      const double scale = norm_ * inv_H_;
      for (std::size_t k = 0; k < n; ++k) {
        const double r = std::sqrt(r2[k]);
        const double s = 2.0 * (r * inv_H_);
        const double t = std::max(2.0 - s, 0.0), u = std::max(1.0 - s, 0.0);
        w[k] = norm_ * (0.25 * t * t * t - u * u * u);
        g[k] = scale * (6.0 * u * u - 1.5 * t * t) / std::max(r, 1e-300);
      }
      return;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const double r = std::sqrt(r2[k]);
      const double q = r * inv_H_;
      w[k] = norm_ * f_of<K>(q);
      g[k] = r > 0.0 ? norm_ * inv_H_ * df_of<K>(q) / r : 0.0;
    }
  }

  double f(double q) const {
    switch (kind_) {
      case KernelKind::Cubic:
        return f_of<KernelKind::Cubic>(q);
      case KernelKind::Quintic:
        return f_of<KernelKind::Quintic>(q);
      case KernelKind::WendlandC2:
        return f_of<KernelKind::WendlandC2>(q);
    }
    return 0.0;
  }

  double df(double q) const {
    switch (kind_) {
      case KernelKind::Cubic:
        return df_of<KernelKind::Cubic>(q);
      case KernelKind::Quintic:
        return df_of<KernelKind::Quintic>(q);
      case KernelKind::WendlandC2:
        return df_of<KernelKind::WendlandC2>(q);
    }
    return 0.0;
  }

  template <KernelKind K>
  static double f_of(double q) {
    if (q >= 1.0) return 0.0;
    switch (K) {
      case KernelKind::Cubic: {
        const double s = 2.0 * q;
        if (s < 1.0) return 1.0 - 1.5 * s * s + 0.75 * s * s * s;
        const double t = 2.0 - s;
        return 0.25 * t * t * t;
      }
      case KernelKind::Quintic: {
        const double s = 3.0 * q;
        const double a = 3.0 - s, b = 2.0 - s, c = 1.0 - s;
        double w = a * a * a * a * a;
        if (s < 2.0) w -= 6.0 * b * b * b * b * b;
        if (s < 1.0) w += 15.0 * c * c * c * c * c;
        return w;
      }
      case KernelKind::WendlandC2: {
        const double t = 1.0 - q;
        if constexpr (D == 1) return t * t * t * (1.0 + 3.0 * q);
        return t * t * t * t * (1.0 + 4.0 * q);
      }
    }
    return 0.0;
  }

  template <KernelKind K>
  static double df_of(double q) {
    if (q >= 1.0) return 0.0;
    switch (K) {
      case KernelKind::Cubic: {
        const double s = 2.0 * q;
        if (s < 1.0) return 2.0 * (-3.0 * s + 2.25 * s * s);
        const double t = 2.0 - s;
        return 2.0 * (-0.75 * t * t);
      }
      case KernelKind::Quintic: {
        const double s = 3.0 * q;
        const double a = 3.0 - s, b = 2.0 - s, c = 1.0 - s;
        double w = -5.0 * a * a * a * a;
        if (s < 2.0) w += 30.0 * b * b * b * b;
        if (s < 1.0) w -= 75.0 * c * c * c * c;
        return 3.0 * w;
      }
      case KernelKind::WendlandC2: {
        const double t = 1.0 - q;
        if constexpr (D == 1) return -12.0 * q * t * t;
        return -20.0 * q * t * t * t;
      }
    }
    return 0.0;
  }

  KernelKind kind_;
  double H_;
  double inv_H_;
  double norm_;
};

}  // namespace hybridsph
