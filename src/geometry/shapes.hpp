// Shapes of fluid blocks and obstacles (issue 10): a shape is a signed distance (negative
// inside), a bounding box and, when a closed form is known, its exact volume inside a clip box.
// Boolean shapes (intersection, difference) combine them. Coordinates beyond the case's
// dimension are ignored (they are zero).
#pragma once

#include "hybridsph/case.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hybridsph::geometry {

inline constexpr double kUnbounded = 1e300;  ///< bounds of an unbounded shape (a half-space)

class Shape;
using ShapePtr = std::shared_ptr<const Shape>;

class Shape {
 public:
  explicit Shape(int dim) : dim_(dim) {}
  virtual ~Shape() = default;
  int dim() const { return dim_; }
  /// Signed distance to the surface: < 0 inside, > 0 outside. Exact for box, sphere, cylinder,
  /// half-space and polygon; for the boolean shapes a bound with the right sign whose magnitude
  /// never exceeds the true distance (max of the parts).
  virtual double distance(const Real3& x) const = 0;
  /// A box holding the shape (+-kUnbounded along an axis where it is unbounded).
  virtual Box bounds() const = 0;
  /// The exact volume (length, area) of the shape inside `clip`, if a closed form is known.
  virtual std::optional<double> exact_volume(const Box& clip) const = 0;
  /// Whether the shape is convex (then it holds a box when it holds the box's corners).
  virtual bool convex() const = 0;
  /// The box itself, for a box (exact volumes of intersections with it).
  virtual const Box* as_box() const { return nullptr; }
  bool contains(const Real3& x, double tol = 0.0) const { return distance(x) <= tol; }

 protected:
  int dim_;
};

ShapePtr make_box(int dim, const Box& box);
ShapePtr make_sphere(int dim, const Real3& centre, double radius);
/// A circular cylinder (3D) along `axis` (0, 1, 2), centred at `centre`, `length` long.
ShapePtr make_cylinder(int axis, const Real3& centre, double radius, double length);
/// The half-space {x : (x - point) . normal <= 0}: `normal` points out of it.
ShapePtr make_half_space(int dim, const Real3& point, const Real3& normal);
/// A simple polygon (2D), vertices in either orientation.
ShapePtr make_polygon(const std::vector<std::array<double, 2>>& points);
ShapePtr make_intersection(ShapePtr a, ShapePtr b);
ShapePtr make_difference(ShapePtr a, ShapePtr b);

/// Problems of a polygon's vertex list ("" if none): fewer than 3, a repeated vertex, crossing
/// edges, no area.
std::string polygon_problem(const std::vector<std::array<double, 2>>& points);

/// The box common to a and b in `dim` axes (may be empty), and whether a box is empty.
Box intersect(const Box& a, const Box& b, int dim);
bool is_empty(const Box& b, int dim);

/// The volume of `shape` inside `clip`: exact when a closed form is known, else a midpoint
/// quadrature on a grid of about 2^20 points over the bounding box (relative error about the
/// surface over the grid spacing; `exact` false).
struct Volume {
  double value = 0.0;
  bool exact = true;
};
Volume volume(const Shape& shape, const Box& clip);

/// The height (along `up`, a unit vector) of the highest point of the shape on the line
/// through x along `up`, within `clip`; nullopt if the line misses the shape. Marches by the
/// signed distance (safe for the bounds of the boolean shapes), at least dx/20 a step (features
/// thinner than that along the line may be missed), each exit refined to 1e-9 dx.
std::optional<double> column_top(const Shape& shape, const Real3& x, const Real3& up,
                                 const Box& clip, double dx);

}  // namespace hybridsph::geometry
