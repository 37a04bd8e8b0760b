#include "geometry/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace hybridsph::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

double dot(const Real3& a, const Real3& b, int dim) {
  double s = 0.0;
  for (int k = 0; k < dim; ++k) s += a[k] * b[k];
  return s;
}

bool box_inside(const Box& inner, const Box& outer, int dim) {
  for (int k = 0; k < dim; ++k)
    if (inner.lo[k] < outer.lo[k] || inner.hi[k] > outer.hi[k]) return false;
  return true;
}

double box_volume(const Box& b, int dim) {
  double v = 1.0;
  for (int k = 0; k < dim; ++k) v *= std::max(0.0, b.hi[k] - b.lo[k]);
  return v;
}

bool is_finite_box(const Box& b, int dim) {
  for (int k = 0; k < dim; ++k)
    if (b.lo[k] <= -kUnbounded || b.hi[k] >= kUnbounded) return false;
  return true;
}

/// Whether a convex shape holds the box (all its corners).
bool holds_box(const Shape& s, const Box& b, int dim) {
  if (!s.convex()) return false;
  for (int corner = 0; corner < (1 << dim); ++corner) {
    Real3 x{0, 0, 0};
    for (int k = 0; k < dim; ++k) x[k] = (corner >> k) & 1 ? b.hi[k] : b.lo[k];
    if (s.distance(x) > 0) return false;
  }
  return true;
}

class BoxShape : public Shape {
 public:
  BoxShape(int dim, const Box& b) : Shape(dim), b_(b) {}
  double distance(const Real3& x) const override {
    double outside2 = 0.0, inside = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < dim_; ++k) {
      const double c = 0.5 * (b_.lo[k] + b_.hi[k]), h = 0.5 * (b_.hi[k] - b_.lo[k]);
      const double q = std::abs(x[k] - c) - h;
      if (q > 0) outside2 += q * q;
      inside = std::max(inside, q);
    }
    return outside2 > 0 ? std::sqrt(outside2) : inside;
  }
  Box bounds() const override { return b_; }
  std::optional<double> exact_volume(const Box& clip) const override {
    return box_volume(intersect(b_, clip, dim_), dim_);
  }
  bool convex() const override { return true; }
  const Box* as_box() const override { return &b_; }

 private:
  Box b_;
};

class SphereShape : public Shape {
 public:
  SphereShape(int dim, const Real3& c, double r) : Shape(dim), c_(c), r_(r) {}
  double distance(const Real3& x) const override {
    double d2 = 0.0;
    for (int k = 0; k < dim_; ++k) d2 += (x[k] - c_[k]) * (x[k] - c_[k]);
    return std::sqrt(d2) - r_;
  }
  Box bounds() const override {
    Box b;
    for (int k = 0; k < dim_; ++k) b.lo[k] = c_[k] - r_, b.hi[k] = c_[k] + r_;
    return b;
  }
  std::optional<double> exact_volume(const Box& clip) const override {
    if (is_empty(intersect(bounds(), clip, dim_), dim_)) return 0.0;
    if (!box_inside(bounds(), clip, dim_)) return std::nullopt;
    return dim_ == 1 ? 2 * r_ : dim_ == 2 ? kPi * r_ * r_ : 4.0 / 3.0 * kPi * r_ * r_ * r_;
  }
  bool convex() const override { return true; }

 private:
  Real3 c_;
  double r_;
};

class CylinderShape : public Shape {
 public:
  CylinderShape(int axis, const Real3& c, double r, double length)
      : Shape(3), axis_(axis), c_(c), r_(r), half_(0.5 * length) {}
  double distance(const Real3& x) const override {
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k)
      if (k != axis_) d2 += (x[k] - c_[k]) * (x[k] - c_[k]);
    const double dr = std::sqrt(d2) - r_, da = std::abs(x[axis_] - c_[axis_]) - half_;
    const double out = std::hypot(std::max(dr, 0.0), std::max(da, 0.0));
    return out > 0 ? out : std::max(dr, da);
  }
  Box bounds() const override {
    Box b;
    for (int k = 0; k < 3; ++k) {
      const double h = k == axis_ ? half_ : r_;
      b.lo[k] = c_[k] - h, b.hi[k] = c_[k] + h;
    }
    return b;
  }
  std::optional<double> exact_volume(const Box& clip) const override {
    if (is_empty(intersect(bounds(), clip, 3), 3)) return 0.0;
    if (!box_inside(bounds(), clip, 3)) return std::nullopt;
    return kPi * r_ * r_ * 2 * half_;
  }
  bool convex() const override { return true; }

 private:
  int axis_;
  Real3 c_;
  double r_, half_;
};

class HalfSpaceShape : public Shape {
 public:
  HalfSpaceShape(int dim, const Real3& p, const Real3& n) : Shape(dim), p_(p), n_{0, 0, 0} {
    const double norm = std::sqrt(dot(n, n, dim));
    for (int k = 0; k < dim; ++k) n_[k] = n[k] / norm;
  }
  double distance(const Real3& x) const override {
    double s = 0.0;
    for (int k = 0; k < dim_; ++k) s += (x[k] - p_[k]) * n_[k];
    return s;
  }
  Box bounds() const override {
    Box b;
    for (int k = 0; k < dim_; ++k) b.lo[k] = -kUnbounded, b.hi[k] = kUnbounded;
    return b;
  }
  /// Volume of {x in clip : n.x <= n.p}: with every n_k > 0 (axes flipped where n_k < 0, axes
  /// with n_k = 0 contributing their width), sum over the corners v of (-1)^(corners at hi)
  /// max(0, d - n.v)^m / (m! prod n_k) (the inclusion-exclusion formula for a simplex cut by a
  /// box; e.g. Barrow & Smith 1979, Amer. Math. Monthly 86, 50).
  std::optional<double> exact_volume(const Box& clip) const override {
    if (!is_finite_box(clip, dim_)) return std::nullopt;
    double d = dot(n_, p_, dim_);
    double width = 1.0, denom = 1.0;
    std::vector<std::pair<double, double>> axes;  // (lo, hi) after the flip, n_k > 0
    std::vector<double> normal;
    for (int k = 0; k < dim_; ++k) {
      const double lo = clip.lo[k], hi = clip.hi[k];
      if (!(hi > lo)) return 0.0;
      if (std::abs(n_[k]) < 1e-12) {
        width *= hi - lo;
        continue;
      }
      if (n_[k] > 0) {
        axes.emplace_back(lo, hi);
        normal.push_back(n_[k]);
      } else {
        axes.emplace_back(-hi, -lo);
        normal.push_back(-n_[k]);
      }
    }
    const int m = static_cast<int>(axes.size());
    if (m == 0) return d >= 0 ? width : 0.0;  // n ~ 0 cannot happen (normalised)
    double fact = 1.0;
    for (int k = 0; k < m; ++k) denom *= normal[k], fact *= (k + 1);
    double sum = 0.0;
    for (int corner = 0; corner < (1 << m); ++corner) {
      double nv = 0.0;
      int highs = 0;
      for (int k = 0; k < m; ++k) {
        const bool high = (corner >> k) & 1;
        highs += high;
        nv += normal[k] * (high ? axes[k].second : axes[k].first);
      }
      const double t = std::max(0.0, d - nv);
      sum += (highs % 2 ? -1.0 : 1.0) * std::pow(t, m);
    }
    double full = 1.0;
    for (int k = 0; k < m; ++k) full *= axes[k].second - axes[k].first;
    const double v = std::clamp(sum / (fact * denom), 0.0, full);
    return v * width;
  }
  bool convex() const override { return true; }

 private:
  Real3 p_, n_;
};

using Point2 = std::array<double, 2>;

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

bool on_segment(const Point2& p, const Point2& a, const Point2& b) {
  return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
         std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]);
}

bool segments_meet(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  return (d1 == 0 && on_segment(a, c, d)) || (d2 == 0 && on_segment(b, c, d)) ||
         (d3 == 0 && on_segment(c, a, b)) || (d4 == 0 && on_segment(d, a, b));
}

double signed_area(const std::vector<Point2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Point2& u = p[i];
    const Point2& v = p[(i + 1) % p.size()];
    a += u[0] * v[1] - v[0] * u[1];
  }
  return 0.5 * a;
}

class PolygonShape : public Shape {
 public:
  explicit PolygonShape(std::vector<Point2> p) : Shape(2), p_(std::move(p)) {}
  double distance(const Real3& x) const override {
    double d2 = std::numeric_limits<double>::infinity();
    bool inside = false;
    const std::size_t n = p_.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Point2& a = p_[j];
      const Point2& b = p_[i];
      const double ex = b[0] - a[0], ey = b[1] - a[1];
      const double wx = x[0] - a[0], wy = x[1] - a[1];
      const double t = std::clamp((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0, 1.0);
      const double dx = wx - t * ex, dy = wy - t * ey;
      d2 = std::min(d2, dx * dx + dy * dy);
      if ((a[1] > x[1]) != (b[1] > x[1]) &&
          x[0] < a[0] + (x[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
        inside = !inside;
    }
    return inside ? -std::sqrt(d2) : std::sqrt(d2);
  }
  Box bounds() const override {
    Box b;
    b.lo = {p_[0][0], p_[0][1], 0};
    b.hi = b.lo;
    for (const auto& q : p_)
      for (int k = 0; k < 2; ++k)
        b.lo[k] = std::min(b.lo[k], q[k]), b.hi[k] = std::max(b.hi[k], q[k]);
    return b;
  }
  std::optional<double> exact_volume(const Box& clip) const override {
    if (is_empty(intersect(bounds(), clip, 2), 2)) return 0.0;
    if (!box_inside(bounds(), clip, 2)) return std::nullopt;
    return std::abs(signed_area(p_));
  }
  bool convex() const override {
    const std::size_t n = p_.size();
    int sign = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double c = cross(p_[i], p_[(i + 1) % n], p_[(i + 2) % n]);
      const int s = c > 0 ? 1 : c < 0 ? -1 : 0;
      if (s != 0 && sign != 0 && s != sign) return false;
      if (s != 0) sign = s;
    }
    return true;
  }

 private:
  std::vector<Point2> p_;
};

class IntersectionShape : public Shape {
 public:
  IntersectionShape(ShapePtr a, ShapePtr b) : Shape(a->dim()), a_(std::move(a)), b_(std::move(b)) {}
  double distance(const Real3& x) const override {
    return std::max(a_->distance(x), b_->distance(x));
  }
  Box bounds() const override { return intersect(a_->bounds(), b_->bounds(), dim_); }
  std::optional<double> exact_volume(const Box& clip) const override {
    const Box both = intersect(bounds(), clip, dim_);
    if (is_empty(both, dim_)) return 0.0;
    if (const Box* box = a_->as_box()) return b_->exact_volume(intersect(*box, clip, dim_));
    if (const Box* box = b_->as_box()) return a_->exact_volume(intersect(*box, clip, dim_));
    // One part holds the other (within the clip box): the smaller part's volume.
    const Box ab = intersect(a_->bounds(), clip, dim_), bb = intersect(b_->bounds(), clip, dim_);
    if (is_finite_box(bb, dim_) && holds_box(*a_, bb, dim_)) return b_->exact_volume(clip);
    if (is_finite_box(ab, dim_) && holds_box(*b_, ab, dim_)) return a_->exact_volume(clip);
    return std::nullopt;
  }
  bool convex() const override { return a_->convex() && b_->convex(); }

 private:
  ShapePtr a_, b_;
};

class DifferenceShape : public Shape {
 public:
  DifferenceShape(ShapePtr a, ShapePtr b) : Shape(a->dim()), a_(std::move(a)), b_(std::move(b)) {}
  double distance(const Real3& x) const override {
    return std::max(a_->distance(x), -b_->distance(x));
  }
  Box bounds() const override { return a_->bounds(); }
  std::optional<double> exact_volume(const Box& clip) const override {
    const auto va = a_->exact_volume(clip);
    if (!va) return std::nullopt;
    if (is_empty(intersect(intersect(a_->bounds(), b_->bounds(), dim_), clip, dim_), dim_))
      return va;
    const auto vab = IntersectionShape(a_, b_).exact_volume(clip);
    if (!vab) return std::nullopt;
    return std::max(0.0, *va - *vab);
  }
  bool convex() const override { return false; }

 private:
  ShapePtr a_, b_;
};

}  // namespace

Box intersect(const Box& a, const Box& b, int dim) {
  Box c;
  for (int k = 0; k < dim; ++k)
    c.lo[k] = std::max(a.lo[k], b.lo[k]), c.hi[k] = std::min(a.hi[k], b.hi[k]);
  return c;
}

bool is_empty(const Box& b, int dim) {
  for (int k = 0; k < dim; ++k)
    if (!(b.hi[k] > b.lo[k])) return true;
  return false;
}

ShapePtr make_box(int dim, const Box& box) {
  return std::make_shared<BoxShape>(dim, box);
}
ShapePtr make_sphere(int dim, const Real3& centre, double radius) {
  return std::make_shared<SphereShape>(dim, centre, radius);
}
ShapePtr make_cylinder(int axis, const Real3& centre, double radius, double length) {
  return std::make_shared<CylinderShape>(axis, centre, radius, length);
}
ShapePtr make_half_space(int dim, const Real3& point, const Real3& normal) {
  return std::make_shared<HalfSpaceShape>(dim, point, normal);
}
ShapePtr make_polygon(const std::vector<std::array<double, 2>>& points) {
  return std::make_shared<PolygonShape>(points);
}
ShapePtr make_intersection(ShapePtr a, ShapePtr b) {
  return std::make_shared<IntersectionShape>(std::move(a), std::move(b));
}
ShapePtr make_difference(ShapePtr a, ShapePtr b) {
  return std::make_shared<DifferenceShape>(std::move(a), std::move(b));
}

std::string polygon_problem(const std::vector<std::array<double, 2>>& p) {
  const std::size_t n = p.size();
  if (n < 3) return "a polygon of " + std::to_string(n) + " vertices";
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (p[i] == p[j])
        return "vertices " + std::to_string(i) + " and " + std::to_string(j) + " coincide";
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // adjacent edges share a vertex
      if (segments_meet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
        return "edges " + std::to_string(i) + " and " + std::to_string(j) + " cross";
    }
  double extent = 0.0;
  for (const auto& q : p) extent = std::max({extent, std::abs(q[0]), std::abs(q[1])});
  if (std::abs(signed_area(p)) <= 1e-12 * extent * extent) return "the polygon has no area";
  return "";
}

Volume volume(const Shape& shape, const Box& clip) {
  const int dim = shape.dim();
  if (auto v = shape.exact_volume(clip)) return {*v, true};
  const Box b = intersect(shape.bounds(), clip, dim);
  if (is_empty(b, dim)) return {0.0, true};
  const int n = static_cast<int>(std::ceil(std::pow(double(1 << 20), 1.0 / dim)));
  std::array<int, 3> count{1, 1, 1};
  Real3 h{0, 0, 0};
  for (int k = 0; k < dim; ++k) count[k] = n, h[k] = (b.hi[k] - b.lo[k]) / n;
  std::int64_t inside = 0;
  Real3 x{0, 0, 0};
  for (int c = 0; c < count[2]; ++c)
    for (int j = 0; j < count[1]; ++j)
      for (int i = 0; i < count[0]; ++i) {
        const std::array<int, 3> idx{i, j, c};
        for (int k = 0; k < dim; ++k) x[k] = b.lo[k] + (idx[k] + 0.5) * h[k];
        if (shape.distance(x) <= 0) ++inside;
      }
  double cell = 1.0;
  for (int k = 0; k < dim; ++k) cell *= h[k];
  return {static_cast<double>(inside) * cell, false};
}

std::optional<double> column_top(const Shape& shape, const Real3& x, const Real3& up,
                                 const Box& clip, double dx) {
  const int dim = shape.dim();
  const Box b = intersect(shape.bounds(), clip, dim);
  const double eps = 1e-9 * dx;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = -t0;
  for (int k = 0; k < dim; ++k) {
    if (std::abs(up[k]) < 1e-14) {
      if (x[k] < b.lo[k] - eps || x[k] > b.hi[k] + eps) return std::nullopt;
      continue;
    }
    double a = (b.lo[k] - x[k]) / up[k], c = (b.hi[k] - x[k]) / up[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  if (!(t1 >= t0)) return std::nullopt;
  auto inside = [&](double t) {
    Real3 p{0, 0, 0};
    for (int k = 0; k < dim; ++k) p[k] = x[k] + t * up[k];
    return shape.distance(p);
  };
  // March up the line by the signed distance (never past the surface), at least dx/20 a step;
  // each exit from the shape is refined by bisection to 1e-9 dx. The last exit is the top.
  std::optional<double> top;
  double t = t0;
  double s = inside(t);
  while (t < t1) {
    const double next = std::min(t1, t + std::max(std::abs(s), 0.05 * dx));
    const double s_next = inside(next);
    if (s <= 0 && s_next > 0) {  // an exit in (t, next]
      double lo = t, hi = next;
      while (hi - lo > eps) {
        const double mid = 0.5 * (lo + hi);
        (inside(mid) <= 0 ? lo : hi) = mid;
      }
      top = lo;
    }
    t = next;
    s = s_next;
  }
  if (s <= 0) top = t1;  // inside up to the top of the clip box
  if (!top) return std::nullopt;
  return dot(x, up, dim) + *top;
}

}  // namespace hybridsph::geometry
