// Case-file schema: YAML text -> Case, with one-line messages naming the file, line and key.
// The YAML toolkit (Reader, Value, Map, --set overrides) is config/reader.hpp; each method reads
// its own parameters in its room (src/methods/<name>/method.cpp). Each section of the case file
// reads as a short list of get()/need() calls.
#include "hybridsph/case.hpp"

#include "config/reader.hpp"
#include "geometry/lattice.hpp"
#include "geometry/particle_import.hpp"
#include "geometry/shapes.hpp"
#include "hybridsph/io/fields.hpp"
#include "hybridsph/scene.hpp"
#include "methods/registry.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

namespace hybridsph {
namespace {

using namespace config;

// --- the sections of a case file --------------------------------------------------------------

const Names kTopKeys{"name",   "dimension", "domain",        "periodic", "resolution", "kernel",
                     "fluid",  "walls",     "obstacles",     "material", "method",     "time",
                     "output", "effects",   "decomposition", "escape"};

// Ranges of the physical inputs: wide enough for any liquid or gas case in SI units, narrow
// enough that no product the solver forms (rho0 c0^2, m v^2, cells per axis, ...) leaves the
// range of a double or of a 64-bit count.
const Range kDensityRange = between(1e-12, false, 1e12, false);                 // kg/m^3
const Range kMassRange = between(1e-100, false, 1e100, false);                  // kg
const Range kVelocityRange = between(-2.99792458e8, true, 2.99792458e8, true);  // slower than light
const Range kCoordinateRange = between(-1e12, false, 1e12, false);              // m
const Range kSpacingRange = between(1e-12, false, 1e12, false);                 // m
constexpr double kMaxSteps = 1e12;        ///< time.end / time.dt
constexpr double kMaxCells = 2147483647;  ///< cells of the grid (2^31 - 1: int cell ids)
constexpr double kMaxParticles = 1e12;    ///< over all fluid blocks

/// A number that must satisfy `basic` (its message as before, e.g. "> 0") and then lie in the
/// range this solver accepts.
double sane_number(const Value& v, const Range& basic, const Range& sane) {
  const double x = v.number(basic);
  if (!sane.contains(x))
    v.fail("got " + clip(v.node().Scalar()) + ", outside the range this solver accepts",
           sane.text());
  return x;
}

/// Axis names usable in this dimension: {"x", "y"} for 2.
Names axis_names(int dimension) {
  Names names;
  for (int a = 0; a < dimension; ++a) names.emplace_back(1, kAxes[a]);
  return names;
}

std::string dimension_note(int dimension) {
  return " (dimension " + std::to_string(dimension) + ")";
}

/// A box as read, with its lo and hi entries for messages about them.
struct BoxEntry {
  Box box;
  Value lo, hi;
};

/// lo and hi of a box, each a list of `dimension` numbers, hi > lo on every axis.
BoxEntry read_box(const Value& v, int dimension) {
  Map m(v, Names{"lo", "hi"});
  std::string expected = "a list of " + std::to_string(dimension) + " numbers";
  BoxEntry b{{}, m.need("lo", expected), m.need("hi", expected)};
  b.box = Box{b.lo.vector(dimension, kCoordinateRange), b.hi.vector(dimension, kCoordinateRange)};
  for (int a = 0; a < dimension; ++a)
    if (!(b.box.hi[a] > b.box.lo[a]))
      b.hi.fail("hi[" + std::to_string(a) + "] = " + number_text(b.box.hi[a]) +
                    " is not above lo[" + std::to_string(a) + "] = " + number_text(b.box.lo[a]),
                "hi > lo on every axis");
  return b;
}

std::string box_text(const Box& b, int dimension) {
  std::string s;
  for (int a = 0; a < dimension; ++a)
    s += (a ? " x " : "") + std::string("[") + number_text(b.lo[a]) + ", " + number_text(b.hi[a]) +
         "]";
  return s;
}

void read_method(const Value& v, Case& c) {
  const Names names = method_names();
  Map m(v, "a map with key type (" + one_of(names) + ") and that method's parameters");
  // Check keys against the named type when it is readable, else against every method's keys.
  const MethodRoom* named = nullptr;
  if (auto t = m.get("type"))
    if (auto text = scalar_text(t->node())) named = find_method(*text);
  if (named) {
    Names allowed{"type"};
    for (const auto& k : named->keys()) allowed.push_back(k);
    auto hint = [&](const std::string& key) -> std::string {
      Names owners;
      for (const MethodRoom* room : methods()) {
        const Names keys = room->keys();
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) owners.push_back(room->name());
      }
      if (owners.empty()) return "";
      return " (" + key + " is a parameter of method type " + join(owners, " and ") + ")";
    };
    m.check_keys(allowed, std::string(" for method type ") + named->name(), hint);
  } else {
    Names all{"type"};
    for (const MethodRoom* room : methods())
      for (const auto& k : room->keys())
        if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
    m.check_keys(all);
  }
  std::vector<std::pair<std::string, const MethodRoom*>> options;
  for (const MethodRoom* room : methods()) options.emplace_back(room->name(), room);
  c.method.room = m.need("type", one_of(names)).choice(options);
  c.method.type = c.method.room->name();
  c.method.params = c.method.room->read(m);
}

// --- shapes (fluid blocks and obstacles) -------------------------------------------------------

const Names kShapeKeys{"box", "sphere", "circle", "cylinder", "half_space", "polygon"};
const Names kBooleanKeys{"minus", "intersect"};
const Names kBlockKeys{"velocity", "dx", "density", "pressure", "mass", "initial"};
const Range kLengthRange = between(0, true, 1e12, false);  // radii, lengths (m)

Names concat(Names a, const Names& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string point_text(const Real3& x, int dimension) {
  std::string s = "(";
  for (int a = 0; a < dimension; ++a) s += (a ? ", " : "") + number_text(x[a]);
  return s + ")";
}

/// One shape key's value: the shape, read and checked.
geometry::ShapePtr read_one_shape(const std::string& kind, const Value& v, int dim,
                                  std::optional<BoxEntry>* box_entry) {
  const std::string vec = "a list of " + std::to_string(dim) + " numbers";
  if (kind == "box") {
    BoxEntry b = read_box(v, dim);
    if (box_entry) *box_entry = b;
    return geometry::make_box(dim, b.box);
  }
  if (kind == "sphere" || kind == "circle") {
    if (kind == "circle" && dim != 2)
      v.fail("a circle is a 2D shape" + dimension_note(dim),
             dim == 3 ? "sphere (or cylinder) in 3D" : "sphere in 1D (an interval)");
    Map m(v, Names{"centre", "radius"});
    const Real3 centre = m.need("centre", vec).vector(dim, kCoordinateRange);
    const double r = sane_number(m.need("radius", "a number > 0"), above(0), kLengthRange);
    return geometry::make_sphere(dim, centre, r);
  }
  if (kind == "cylinder") {
    if (dim != 3)
      v.fail("a cylinder is a 3D shape" + dimension_note(dim),
             dim == 2 ? "circle (a cylinder's cross-section) in 2D" : "box in 1D");
    Map m(v, Names{"axis", "centre", "radius", "length"});
    const int axis =
        m.need("axis", "x, y or z")
            .choice(std::vector<std::pair<std::string, int>>{{"x", 0}, {"y", 1}, {"z", 2}});
    const Real3 centre = m.need("centre", vec).vector(dim, kCoordinateRange);
    const double r = sane_number(m.need("radius", "a number > 0"), above(0), kLengthRange);
    const double length = sane_number(m.need("length", "a number > 0"), above(0), kLengthRange);
    return geometry::make_cylinder(axis, centre, r, length);
  }
  if (kind == "half_space") {
    Map m(v, Names{"point", "normal"});
    const Real3 point = m.need("point", vec).vector(dim, kCoordinateRange);
    const Value nv = m.need("normal", vec + " (pointing out of the region)");
    const Real3 normal = nv.vector(dim, between(-1e12, true, 1e12, true));
    double n2 = 0;
    for (int a = 0; a < dim; ++a) n2 += normal[a] * normal[a];
    if (!(n2 > 1e-200)) nv.fail("the normal is the zero vector", "a nonzero vector");
    return geometry::make_half_space(dim, point, normal);
  }
  // polygon
  if (dim != 2)
    v.fail("a polygon is a 2D shape" + dimension_note(dim),
           dim == 3 ? "box, sphere, cylinder or half_space in 3D" : "box in 1D");
  Map m(v, Names{"points"});
  const std::string expected = "a list of at least 3 points [x, y], in order around the polygon";
  const Value pv = m.need("points", expected);
  std::vector<std::array<double, 2>> points;
  for (const Value& p : pv.list(expected)) {
    const Real3 x = p.vector(2, kCoordinateRange);
    points.push_back({x[0], x[1]});
  }
  const std::string problem = geometry::polygon_problem(points);
  if (!problem.empty()) pv.fail(problem, expected + ", edges that do not cross");
  return geometry::make_polygon(points);
}

/// The shape a map names: exactly one of the shape keys, then its `intersect` and `minus`
/// lists (each item a shape map of its own). `what` names the owner in messages ("block",
/// "obstacle"). `primary` receives the shape key's value, `box_entry` the box as read (a box).
geometry::ShapePtr read_shape(const Map& m, const Value& self, int dim, const std::string& what,
                              std::optional<Value>* primary, std::optional<BoxEntry>* box_entry,
                              std::string* kind_out);

geometry::ShapePtr read_shape_item(const Value& v, int dim) {
  Map m(v, "a map with one shape key (" + join(kShapeKeys) + ")");
  m.check_keys(concat(kShapeKeys, kBooleanKeys));
  return read_shape(m, v, dim, "shape", nullptr, nullptr, nullptr);
}

/// Where an entry was given, for a message about another one: "line N" or "--set KEY".
std::string given_at(const Value& x) {
  return x.line() > 0 ? "line " + std::to_string(x.line()) : "--set " + x.path();
}

geometry::ShapePtr read_shape(const Map& m, const Value& self, int dim, const std::string& what,
                              std::optional<Value>* primary, std::optional<BoxEntry>* box_entry,
                              std::string* kind_out) {
  std::optional<Value> first;
  std::string kind;
  for (const auto& k : kShapeKeys)
    if (auto x = m.get(k)) {
      if (first)
        x->fail("a second shape (" + kind + " given on " + given_at(*first) + ")",
                "one shape per " + what + " (combine shapes with minus and intersect)");
      first = x;
      kind = k;
    }
  if (!first) return nullptr;
  geometry::ShapePtr shape = read_one_shape(kind, *first, dim, box_entry);
  const std::string expected =
      "a list of shapes, each a map with one key among " + join(kShapeKeys);
  if (auto x = m.get("intersect"))
    for (const Value& item : x->list(expected))
      shape = geometry::make_intersection(shape, read_shape_item(item, dim));
  if (auto x = m.get("minus"))
    for (const Value& item : x->list(expected))
      shape = geometry::make_difference(shape, read_shape_item(item, dim));
  if (primary) *primary = first;
  if (kind_out) *kind_out = kind;
  (void)self;
  return shape;
}

/// A fluid block's `file:` entry: the particles it names.
std::shared_ptr<const ImportedParticles> read_file_entry(const Value& v, const Case& c) {
  Map m(v, Names{"path", "format", "positions", "velocities"});
  const Value pv = m.need("path", "the path of a CSV or HDF5 file");
  std::string path = pv.text("the path of a CSV or HDF5 file");
  // A relative path is relative to the case file's folder.
  std::filesystem::path p(path);
  if (p.is_relative()) {
    const auto folder = std::filesystem::path(c.source).parent_path();
    if (!folder.empty()) p = folder / p;
  }
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  enum class Format { Csv, Hdf5 };
  std::optional<Format> format;
  if (ext == ".csv" || ext == ".txt") format = Format::Csv;
  if (ext == ".h5" || ext == ".hdf5") format = Format::Hdf5;
  if (auto f = m.get("format"))
    format = f->choice(
        std::vector<std::pair<std::string, Format>>{{"csv", Format::Csv}, {"hdf5", Format::Hdf5}});
  if (!format)
    pv.fail("cannot tell the format of '" + clip(path) + "' from its extension",
            "a .csv, .h5 or .hdf5 file, or format: csv | hdf5");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    pv.fail("cannot read '" + clip(p.string()) + "': no such file",
            "the path of a readable particle file (relative to the case file's folder)");
  std::string positions = "fluid/position", velocities;
  if (auto x = m.get("positions")) {
    if (*format != Format::Hdf5)
      x->fail("positions names an HDF5 dataset",
              "no positions key for a CSV file (its columns are x, y[, z][, vx, vy[, vz]])");
    positions = x->text("an HDF5 dataset path");
  }
  if (auto x = m.get("velocities")) {
    if (*format != Format::Hdf5)
      x->fail("velocities names an HDF5 dataset",
              "no velocities key for a CSV file (its columns are x, y[, z][, vx, vy[, vz]])");
    velocities = x->text("an HDF5 dataset path");
  }
  try {
    auto out = std::make_shared<ImportedParticles>(
        *format == Format::Csv
            ? geometry::read_csv_particles(p.string(), c.dimension)
            : geometry::read_hdf5_particles(p.string(), c.dimension, positions, velocities));
    for (std::size_t i = 0; i < out->x.size(); ++i) {
      for (int a = 0; a < c.dimension; ++a)
        if (!kCoordinateRange.contains(out->x[i][a]) || out->x[i][a] < c.domain.lo[a] ||
            out->x[i][a] > c.domain.hi[a])
          v.fail("particle " + std::to_string(i) + " at " + point_text(out->x[i], c.dimension) +
                     " lies outside the domain",
                 "particles inside the domain " + box_text(c.domain, c.dimension));
      if (out->has_velocity)
        for (int a = 0; a < c.dimension; ++a)
          if (!kVelocityRange.contains(out->v[i][a]))
            v.fail("particle " + std::to_string(i) + " moves faster than light",
                   "velocities " + kVelocityRange.text());
    }
    return out;
  } catch (const geometry::ImportError& e) {
    pv.fail(e.what(), "a CSV file of rows x, y[, z][, vx, vy[, vz]] or an HDF5 file with an N x " +
                          std::to_string(c.dimension) + " positions dataset");
  }
}

/// Checks that a shape lies inside the domain, where it is bounded.
void check_inside_domain(const geometry::Shape& shape, const Value& where, const std::string& kind,
                         const Case& c) {
  const Box b = shape.bounds();
  for (int a = 0; a < c.dimension; ++a) {
    const double tol = 1e-9 * (c.domain.hi[a] - c.domain.lo[a]);
    const std::string axis(1, kAxes[a]);
    if (b.lo[a] > -geometry::kUnbounded && b.lo[a] < c.domain.lo[a] - tol)
      where.fail("the " + kind + " reaches " + axis + " = " + number_text(b.lo[a]) +
                     ", outside the domain (lo[" + std::to_string(a) +
                     "] = " + number_text(c.domain.lo[a]) + ")",
                 "a shape inside the domain " + box_text(c.domain, c.dimension) +
                     " (cut it with intersect)");
    if (b.hi[a] < geometry::kUnbounded && b.hi[a] > c.domain.hi[a] + tol)
      where.fail("the " + kind + " reaches " + axis + " = " + number_text(b.hi[a]) +
                     ", outside the domain (hi[" + std::to_string(a) +
                     "] = " + number_text(c.domain.hi[a]) + ")",
                 "a shape inside the domain " + box_text(c.domain, c.dimension) +
                     " (cut it with intersect)");
  }
}

/// Whether some site of the lattice of spacing dx lies strictly inside both shapes (their
/// particles would sit on top of each other); a grid of at most ~4e6 points over the common
/// bounding box when the lattice would be larger.
bool shapes_overlap(const geometry::Shape& a, const geometry::Shape& b, const Case& c, double dx) {
  const int dim = c.dimension;
  const Box both =
      geometry::intersect(geometry::intersect(a.bounds(), b.bounds(), dim), c.domain, dim);
  const double tol = 1e-9 * dx;
  for (int k = 0; k < dim; ++k)
    if (!(both.hi[k] > both.lo[k] + tol)) return false;
  bool found = false;
  if (geometry::sites_in(dim, both, dx) <= 4e6) {
    const auto L = geometry::lattice_cell(dim, fluid_lattice(c), dx);
    Real3 origin = c.domain.lo;
    for (int k = 0; k < dim; ++k) origin[k] += L.inset;
    geometry::for_each_site(dim, L, origin, both, tol, [&](const Real3& x) {
      found = found || (a.distance(x) < -tol && b.distance(x) < -tol);
    });
    return found;
  }
  const int n = static_cast<int>(std::ceil(std::pow(4e6, 1.0 / dim)));
  std::array<int, 3> count{1, 1, 1};
  for (int k = 0; k < dim; ++k) count[k] = n;
  Real3 x{0, 0, 0};
  for (int z = 0; z < count[2] && !found; ++z)
    for (int y = 0; y < count[1] && !found; ++y)
      for (int i = 0; i < count[0] && !found; ++i) {
        const std::array<int, 3> idx{i, y, z};
        for (int k = 0; k < dim; ++k)
          x[k] = both.lo[k] + (idx[k] + 0.5) * (both.hi[k] - both.lo[k]) / n;
        found = a.distance(x) < -tol && b.distance(x) < -tol;
      }
  return found;
}

/// The number of the scene lattice's sites in a block (domain faces kept at the inset), when
/// the enumeration is small (else the volume's estimate).
double lattice_count(const FluidBlock& block, const Case& c, double dx) {
  const int dim = c.dimension;
  const auto L = geometry::lattice_cell(dim, fluid_lattice(c), dx);
  Box region = c.domain;
  Real3 origin = c.domain.lo;
  for (int k = 0; k < dim; ++k) {
    origin[k] += L.inset;
    region.lo[k] += L.inset;
    region.hi[k] -= L.inset;
  }
  region = geometry::intersect(region, block.box, dim);
  if (geometry::sites_in(dim, region, dx) > 4e6) return block.volume / std::pow(dx, dim);
  const double tol = 1e-9 * dx;
  double n = 0;
  geometry::for_each_site(dim, L, origin, region, tol, [&](const Real3& x) {
    if (block.shape->distance(x) <= tol) ++n;
  });
  return n;
}

void read_fluid(const Value& v, Case& c) {
  const int dim = c.dimension;
  auto blocks =
      v.list("a list of fluid blocks, each a map with a shape (box: {lo: ..., hi: ...}, " +
             join(Names(kShapeKeys.begin() + 1, kShapeKeys.end())) + ") or a file");
  if (blocks.empty()) v.fail("the scene is empty (no fluid block)", "at least one fluid block");
  double total = 0;
  std::vector<Value> block_values;
  for (const Value& b : blocks) {
    Map m(b, "a map with a shape and the block's settings");
    m.check_keys(concat(concat(concat(kShapeKeys, Names{"file"}), kBooleanKeys), kBlockKeys));
    FluidBlock block;
    std::optional<Value> primary;
    std::optional<BoxEntry> box;
    std::string kind;
    geometry::ShapePtr shape = read_shape(m, b, dim, "block", &primary, &box, &kind);
    const auto file = m.get("file");
    if (file && shape)
      file->fail("a file as well as a shape (" + kind + " given on " + given_at(*primary) + ")",
                 "either a shape or a file per block");
    if (!file && !shape)
      m.need("box", "a map {lo: [...], hi: [...]}, another shape (" +
                        join(Names(kShapeKeys.begin() + 1, kShapeKeys.end())) + ") or a file");
    if (auto x = m.get("velocity")) block.velocity = x->vector(dim, kVelocityRange);
    if (auto x = m.get("dx")) block.dx = sane_number(*x, above(0), kSpacingRange);
    if (auto x = m.get("density")) block.density = sane_number(*x, above(0), kDensityRange);
    if (auto x = m.get("pressure"))
      block.pressure = x->number(c.method.room->compressible() ? above(0) : kAnyReal);
    if (auto x = m.get("mass")) block.mass = sane_number(*x, above(0), kMassRange);
    if (auto x = m.get("initial")) {
      block.initial = x->choice(std::vector<std::pair<std::string, InitialState>>{
          {"uniform", InitialState::Uniform}, {"hydrostatic", InitialState::Hydrostatic}});
      if (block.initial == InitialState::Hydrostatic) {
        if (c.method.room->compressible())
          x->fail("a hydrostatic start for method type " + c.method.type + " (a gas)",
                  "initial: uniform with a pressure (a hydrostatic start is for liquids)");
        if (auto p = m.get("pressure"))
          p->fail("a pressure as well as initial: hydrostatic (" + given_at(*x) + ")",
                  "either a pressure or initial: hydrostatic");
        if (auto p = m.get("mass"))
          p->fail("a mass as well as initial: hydrostatic (" + given_at(*x) +
                      "): the start sets each particle's mass from its density",
                  "either a mass or initial: hydrostatic");
        if (!c.effects.gravity)
          x->fail("a hydrostatic start without gravity",
                  "effects.gravity (the rest pressure is density g depth)");
      }
    }
    const double dx = block.dx.value_or(c.dx);
    const Value where = primary ? *primary : *file;

    if (file) {
      if (auto x = m.get("minus"))
        x->fail("minus applies to shapes, not to a file's particles", "minus with a shape");
      if (auto x = m.get("intersect"))
        x->fail("intersect applies to shapes, not to a file's particles", "intersect with a shape");
      block.particles = read_file_entry(*file, c);
      if (block.particles->has_velocity && m.get("velocity"))
        m.get("velocity")
            ->fail("a block velocity as well as the file's velocities",
                   "either velocity or a file with velocities");
      const double n = static_cast<double>(block.particles->x.size());
      block.volume = n * std::pow(dx, dim);
      block.box = Box{c.domain.hi, c.domain.lo};
      for (const auto& x : block.particles->x)
        for (int a = 0; a < dim; ++a)
          block.box.lo[a] = std::min(block.box.lo[a], x[a]),
          block.box.hi[a] = std::max(block.box.hi[a], x[a]);
      total += n;
    } else {
      block.shape = shape;
      if (box) {  // inside the domain (a relative tolerance forgives rounding in the case file)
        for (int a = 0; a < dim; ++a) {
          double tol = 1e-9 * (c.domain.hi[a] - c.domain.lo[a]);
          std::string axis = std::to_string(a);
          if (box->box.lo[a] < c.domain.lo[a] - tol)
            box->lo.fail("lo[" + axis + "] = " + number_text(box->box.lo[a]) +
                             " lies outside the domain (lo[" + axis +
                             "] = " + number_text(c.domain.lo[a]) + ")",
                         "a box inside the domain " + box_text(c.domain, dim));
          if (box->box.hi[a] > c.domain.hi[a] + tol)
            box->hi.fail("hi[" + axis + "] = " + number_text(box->box.hi[a]) +
                             " lies outside the domain (hi[" + axis +
                             "] = " + number_text(c.domain.hi[a]) + ")",
                         "a box inside the domain " + box_text(c.domain, dim));
        }
        // At least one particle at the block's spacing.
        for (int a = 0; a < dim; ++a) {
          double width = box->box.hi[a] - box->box.lo[a];
          if (std::floor(width / dx + 1e-9) < 1)
            where.fail("the block holds no particle: its width " + number_text(width) + " along " +
                           kAxes[a] + " is less than its spacing dx = " + number_text(dx),
                       "a box at least one spacing wide on every axis");
        }
      } else {
        check_inside_domain(*shape, where, kind, c);
      }
      block.box = geometry::intersect(shape->bounds(), c.domain, dim);
      const geometry::Volume vol = geometry::volume(*shape, c.domain);
      block.volume = vol.value;
      block.volume_exact = vol.exact;
      const double estimate = block.volume / std::pow(dx, dim);
      if (estimate > 1e12)
        where.fail("the block would hold " + number_text(estimate) +
                       " particles at dx = " + number_text(dx),
                   "at most 1e12 particles per block (a larger dx)");
      if (lattice_count(block, c, dx) < 1)
        where.fail("the block holds no particle: no site of the scene's lattice (dx = " +
                       number_text(dx) + ") lies inside its " + kind,
                   "a shape at least about one spacing wide on every axis");
      total += estimate;
    }
    if (total > kMaxParticles)
      where.fail("the fluid blocks would hold " + number_text(total) + " particles",
                 "at most 1e12 particles in all (a larger dx)");
    // Blocks must not overlap: their particles would sit on top of each other.
    for (std::size_t k = 0; k < c.fluid.size(); ++k) {
      const FluidBlock& other = c.fluid[k];
      bool overlap = false;
      const bool both_boxes = box && other.shape && other.shape->as_box() && shape->as_box();
      if (both_boxes) {
        overlap = true;
        for (int a = 0; a < dim; ++a) {
          const double tol = 1e-9 * (c.domain.hi[a] - c.domain.lo[a]);
          overlap = overlap && block.box.lo[a] < other.box.hi[a] - tol &&
                    other.box.lo[a] < block.box.hi[a] - tol;
        }
      } else if (block.shape && other.shape) {
        overlap = shapes_overlap(*block.shape, *other.shape, c, dx);
      } else if (block.particles || other.particles) {
        const FluidBlock& points = block.particles ? block : other;
        const FluidBlock& region = block.particles ? other : block;
        if (region.shape)
          for (const auto& x : points.particles->x)
            overlap = overlap || region.shape->distance(x) < -1e-9 * dx;
      }
      if (overlap)
        where.fail("this block " + box_text(block.box, dim) + " overlaps fluid[" +
                       std::to_string(k) + "] " + box_text(other.box, dim),
                   "fluid blocks that do not overlap (their particles would sit on top of "
                   "each other)");
    }
    c.fluid.push_back(block);
  }
}

void read_obstacles(const Value& v, Case& c) {
  const int dim = c.dimension;
  const std::string expected =
      "a list of obstacles, each a map with one shape key among " + join(kShapeKeys);
  for (const Value& item : v.list(expected)) {
    Map m(item, "a map with one shape key (" + join(kShapeKeys) + ")");
    m.check_keys(concat(kShapeKeys, kBooleanKeys));
    std::optional<Value> primary;
    std::string kind;
    geometry::ShapePtr shape = read_shape(m, item, dim, "obstacle", &primary, nullptr, &kind);
    if (!shape)
      item.fail("the obstacle names no shape", "a map with one key among " + join(kShapeKeys));
    Obstacle o;
    o.shape = shape;
    o.box = geometry::intersect(shape->bounds(), c.domain, dim);
    o.volume = geometry::volume(*shape, c.domain).value;
    if (!(o.volume > 0))
      primary->fail("the " + kind + " lies outside the domain " + box_text(c.domain, dim),
                    "an obstacle inside the domain");
    c.obstacles.push_back(o);
  }
  c.walls.obstacles = !c.obstacles.empty();
}
void read_walls(const Value& v, Case& c) {
  Map m(v, Names{"sides", "layers", "repulsion_range", "repulsion_strength"});
  Names sides;
  for (int a = 0; a < c.dimension; ++a) {
    sides.push_back(std::string(1, kAxes[a]) + "-");
    sides.push_back(std::string(1, kAxes[a]) + "+");
  }
  std::vector<std::pair<std::string, int>> options;
  for (std::size_t i = 0; i < sides.size(); ++i) options.emplace_back(sides[i], int(i));
  std::string expected = "a list of sides among " + join(sides) + dimension_note(c.dimension);
  for (const Value& s : m.need("sides", expected).list(expected)) {
    int side = s.choice(options, dimension_note(c.dimension));
    if (c.periodic[side / 2])
      s.fail("side " + sides[side] + " is on the periodic axis " + kAxes[side / 2],
             "walls only on non-periodic axes");
    if (c.walls.sides[side]) s.fail("side " + sides[side] + " is listed twice", "each side once");
    c.walls.sides[side] = true;
  }
  if (auto x = m.get("layers"))
    c.walls.layers = static_cast<int>(x->integer(1, 1000, "an integer >= 1"));
  if (auto x = m.get("repulsion_range"))
    c.walls.repulsion_range = x->number(between(0, true, 2, false));
  if (auto x = m.get("repulsion_strength")) c.walls.repulsion_strength = x->number(at_least(0));
}

void read_effects(const Value& v, Case& c) {
  Map m(v, Names{"gravity", "viscosity"});
  if (auto g = m.get("gravity")) c.effects.gravity = g->vector(c.dimension);
  if (auto visc = m.get("viscosity")) {
    using Model = Effects::Viscosity::Model;
    const std::vector<std::pair<std::string, Model>> models{
        {"artificial", Model::Artificial}, {"laminar", Model::Laminar}, {"damped", Model::Damped}};
    Map vm(*visc, "a map {model: artificial | laminar | damped, alpha: ...}");
    // alpha belongs to the artificial model (the default) and to the damped one, whose
    // viscosity includes the artificial part; the laminar model has none.
    std::optional<std::string> named;
    if (auto model = vm.get("model")) named = scalar_text(model->node());
    if (named == "laminar")
      vm.check_keys(Names{"model"}, " for viscosity model " + *named,
                    [](const std::string& key) -> std::string {
                      return key == "alpha" ? " (alpha applies to models artificial and damped)"
                                            : "";
                    });
    else
      vm.check_keys(Names{"model", "alpha"});
    Effects::Viscosity out;
    if (auto model = vm.get("model")) out.model = model->choice(models);
    if (auto a = vm.get("alpha")) out.alpha = a->number(at_least(0));
    c.effects.viscosity = out;
  }
}

/// A viscosity that is given but not applied. Only effects.viscosity builds a viscosity (an
/// effect the case does not name costs nothing), so a material viscosity without it leaves the
/// fluid inviscid; and the laminar model of a material without viscosity adds nothing.
std::optional<std::string> unused_viscosity_warning(const Case& c) {
  using Model = Effects::Viscosity::Model;
  if (c.material.viscosity > 0 && !c.effects.viscosity)
    return c.warning(
        "material.viscosity",
        number_text(c.material.viscosity) +
            " m^2/s is not applied: the case names no effects.viscosity, so the fluid is inviscid",
        "add effects: {viscosity: {model: laminar}} for this viscosity alone, or {model: damped} "
        "for it plus the artificial one (docs/case-file.md, effects)");
  if (c.effects.viscosity && c.effects.viscosity->model == Model::Laminar &&
      c.material.viscosity == 0)
    return c.warning("effects.viscosity",
                     "model laminar with material.viscosity 0 adds no viscosity",
                     "set material.viscosity (kinematic, m^2/s)");
  return std::nullopt;
}

Case read_case(const YAML::Node& root, Reader& reader) {
  Case c;
  c.source = reader.source();
  Value top(reader, root, "", line_of(root) == kNoLine ? 1 : line_of(root));
  if (root.IsNull())
    top.fail("the case file is empty",
             "a map with at least dimension, domain, resolution, fluid, method and time");
  Map m(top, "a map of case settings (" + join(kTopKeys) + ")");
  m.check_keys(kTopKeys);

  // name
  std::string stem = std::filesystem::path(c.source).stem().string();
  c.name = stem.empty() ? "case" : stem;
  if (auto n = m.get("name")) {
    // The default output folder is out/NAME: the name must stay one folder under out/.
    const std::string expected =
        "a name of at most 100 letters, digits, '_', '-' and '.', starting with a letter, a digit "
        "or '_'";
    c.name = n->text(expected);
    bool ok = !c.name.empty() && c.name.size() <= 100 &&
              (std::isalnum(static_cast<unsigned char>(c.name[0])) || c.name[0] == '_') &&
              std::all_of(c.name.begin(), c.name.end(), [](char ch) {
                return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' ||
                       ch == '.';
              });
    if (!ok) n->fail("got '" + clip(c.name) + "'", expected);
  }

  // geometry
  c.dimension =
      static_cast<int>(m.need("dimension", "1, 2 or 3").integer(1, 3, "an integer 1, 2 or 3"));
  const int dim = c.dimension;
  c.domain = read_box(m.need("domain", "a map {lo: [...], hi: [...]}"), dim).box;
  if (auto p = m.get("periodic")) {
    std::string expected = "a list of axes among " + join(axis_names(dim)) + dimension_note(dim);
    std::vector<std::pair<std::string, int>> axes;
    for (int a = 0; a < dim; ++a) axes.emplace_back(std::string(1, kAxes[a]), a);
    for (const Value& axis : p->list(expected)) {
      int a = axis.choice(axes, dimension_note(dim));
      if (c.periodic[a])
        axis.fail(std::string("axis ") + kAxes[a] + " is listed twice", "each axis once");
      c.periodic[a] = true;
    }
  }
  Map res(m.need("resolution", "a map {dx: ..., lattice: ...}"), Names{"dx", "lattice"});
  const Value dx_value = res.need("dx", "a number > 0");
  {
    c.dx = sane_number(dx_value, above(0), kSpacingRange);
    if (auto l = res.get("lattice"))
      c.lattice = l->choice(std::vector<std::pair<std::string, LatticeKind>>{
          {"cubic", LatticeKind::Cubic}, {"close_packed", LatticeKind::ClosePacked}});
  }
  if (auto k = m.get("kernel")) {
    Map km(*k, Names{"type", "support"});
    if (auto t = km.get("type"))
      c.kernel.kind = t->choice(
          std::vector<std::pair<std::string, KernelKind>>{{"cubic", KernelKind::Cubic},
                                                          {"quintic", KernelKind::Quintic},
                                                          {"wendland_c2", KernelKind::WendlandC2}});
    c.kernel.support = c.kernel.kind == KernelKind::Quintic ? 3.0 : 2.0;
    // At most 10 dx: about 300 neighbours in 2D, 4,200 in 3D (the lattice of a support radius
    // is enumerated to count them; a wider one would not fit the memory estimate).
    if (auto s = km.get("support")) c.kernel.support = s->number(between(1, true, 10, false));
  }
  {  // The cell grid (edge >= the support radius) must stay countable.
    double cells = 1;
    for (int a = 0; a < dim; ++a)
      cells *=
          std::max(1.0, std::floor((c.domain.hi[a] - c.domain.lo[a]) / (c.kernel.support * c.dx)));
    if (cells > kMaxCells)
      dx_value.fail("the domain " + box_text(c.domain, dim) + " would need " + number_text(cells) +
                        " cells of the support radius " + number_text(c.kernel.support * c.dx),
                    "at most 2^31 - 1 cells (a larger dx or a smaller domain)");
  }

  // physics
  if (auto mat = m.get("material")) {
    Map mm(*mat, Names{"rho0", "viscosity"});
    if (auto x = mm.get("rho0")) c.material.rho0 = sane_number(*x, above(0), kDensityRange);
    if (auto x = mm.get("viscosity")) c.material.viscosity = x->number(at_least(0));
  }
  read_method(m.need("method", "a map with key type (" + either(method_names()) + ")"), c);
  if (auto e = m.get("effects")) read_effects(*e, c);  // before fluid: a hydrostatic start needs g
  if (auto o = m.get("obstacles")) read_obstacles(*o, c);
  read_fluid(m.need("fluid", "a list of fluid blocks"), c);
  if (auto w = m.get("walls")) read_walls(*w, c);
  if (auto e = m.get("escape"))
    c.escape = e->choice(std::vector<std::pair<std::string, Case::Escape>>{
        {"remove", Case::Escape::Remove}, {"stop", Case::Escape::Stop}});
  if (auto d = m.get("decomposition")) {
    Map dm(*d, Names{"type", "imbalance"});
    if (auto t = dm.get("type"))
      c.decomposition.type = t->choice(std::vector<std::pair<std::string, DecompositionSpec::Type>>{
          {"slabs", DecompositionSpec::Type::Slabs}, {"metis", DecompositionSpec::Type::Metis}});
    if (auto x = dm.get("imbalance")) c.decomposition.imbalance = x->number(above(1));
  }

  // run control
  {
    Map tm(m.need("time", "a map {end: ..., dt: ..., cfl: ..., max_steps: ...}"),
           Names{"end", "dt", "cfl", "max_steps"});
    c.time.end = tm.need("end", "a number > 0").number(above(0));
    if (auto x = tm.get("dt")) {
      c.time.dt = x->number(above(0));
      if (c.time.end / *c.time.dt > kMaxSteps)
        x->fail("time.end / dt = " + number_text(c.time.end / *c.time.dt) + " steps",
                "at most 1e12 steps (a larger dt)");
    }
    if (auto x = tm.get("cfl")) c.time.cfl = x->number(between(0, true, 1, false));
    if (auto x = tm.get("max_steps"))
      c.time.max_steps =
          x->integer(0, std::numeric_limits<std::int64_t>::max(), "an integer >= 0 (0: unlimited)");
  }
  if (auto o = m.get("output")) {
    Map om(*o, Names{"interval", "fields", "checkpoint_interval"});
    // An interval is counted in whole multiples up to time.end: at most 1e12 of them, the
    // resolution of the run's time (what tells one snapshot time from the next).
    auto interval = [&](const Value& x) {
      const double value = x.number(at_least(0));
      if (value > 0 && c.time.end / value > kMaxSteps)
        x.fail("time.end / interval = " + number_text(c.time.end / value),
               "0 or at least time.end / 1e12 (" + number_text(c.time.end / kMaxSteps) + ")");
      return value;
    };
    if (auto x = om.get("interval")) c.output.interval = interval(*x);
    if (auto x = om.get("checkpoint_interval")) c.output.checkpoint_interval = interval(*x);
    if (auto f = om.get("fields")) {
      const Names known = output_field_names();  // the snapshot table (io/fields.hpp)
      std::string expected = "a list of fields among " + join(known);
      std::vector<std::pair<std::string, std::string>> options;
      for (const auto& name : known) options.emplace_back(name, name);
      c.output.fields.clear();
      for (const Value& field : f->list(expected)) {
        std::string name = field.choice(options);
        if (std::find(c.output.fields.begin(), c.output.fields.end(), name) !=
            c.output.fields.end())
          field.fail("field " + name + " is listed twice", "each field once");
        c.output.fields.push_back(name);
      }
    }
  }
  c.warnings = reader.take_warnings();
  c.source_locations = reader.take_locations();
  if (auto w = unused_viscosity_warning(c)) c.warnings.push_back(*w);
  return c;
}

}  // namespace
// --- public interface --------------------------------------------------------------------------

Case parse_case_text(const std::string& yaml, const std::string& source,
                     const std::vector<std::string>& overrides) {
  Reader reader(source);
  YAML::Node root = load_document(yaml, reader, overrides);
  try {
    return read_case(root, reader);
  } catch (const YAML::Exception& e) {  // not expected: every read above is checked
    int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw CaseError("", line,
                    Reader::format("error", source + ":" + std::to_string(line), "", e.msg,
                                   "expected a valid case file"));
  }
}

/// The largest case file read (16 MiB; docs/case-file.md).
constexpr std::uintmax_t kMaxCaseFileBytes = 16u << 20;

Case parse_case(const std::string& path, const std::vector<std::string>& overrides) {
  auto unreadable = [&](const std::string& why) {
    throw CaseError("", 0,
                    Reader::format("error", path, "", "cannot read the case file: " + why,
                                   "expected the path of a readable YAML case file"));
  };
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) unreadable("no such file");
  if (std::filesystem::is_directory(status)) unreadable("it is a directory");
  // A device or a pipe (/dev/zero) could be read without end: only regular files, and at most
  // kMaxCaseFileBytes of them (a case file is a few kB; the particles of a large scene come
  // from HDF5 files it names).
  if (!std::filesystem::is_regular_file(status))
    unreadable("it is not a regular file (a device, a pipe or a socket)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) unreadable(ec.message());
  if (size > kMaxCaseFileBytes)
    unreadable("it holds " + std::to_string(size) + " bytes, more than the " +
               std::to_string(kMaxCaseFileBytes >> 20) + " MiB a case file may hold");
  std::ifstream in(path, std::ios::binary);
  if (!in) unreadable(std::strerror(errno));
  // Read in chunks, not into a buffer of the limit's size: a case file is a few kB.
  std::string text;
  std::array<char, 1 << 16> chunk;
  while (in.read(chunk.data(), chunk.size()), in.gcount() > 0) {
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxCaseFileBytes) unreadable("it grew past the size limit while read");
  }
  if (in.bad()) unreadable(std::strerror(errno));
  return parse_case_text(text, path, overrides);
}

}  // namespace hybridsph

namespace hybridsph {

std::pair<std::string, int> Case::location(const std::string& key) const {
  // The entry itself, or the nearest enclosing entry the file (or --set) gave.
  std::string where = key;
  for (;;) {
    const auto it = source_locations.find(where);
    if (it != source_locations.end()) return it->second;
    const auto cut = where.find_last_of(".[");
    if (cut == std::string::npos) break;
    where = where.substr(0, cut);
  }
  return {source, 0};
}

CaseError Case::error(const std::string& key, const std::string& problem,
                      const std::string& expected) const {
  const auto [where, line] = location(key);
  return CaseError(key, line,
                   "error: " + where + ": " + key + ": " + problem + "; expected " + expected);
}

std::string Case::warning(const std::string& key, const std::string& problem,
                          const std::string& advice) const {
  return "warning: " + location(key).first + ": " + key + ": " + problem + "; " + advice;
}

}  // namespace hybridsph
