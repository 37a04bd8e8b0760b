// Case-file schema: YAML text -> Case, with one-line messages naming the file, line and key.
// The YAML toolkit (Reader, Value, Map, --set overrides) is config/reader.hpp; each method reads
// its own parameters in its room (src/methods/<name>/method.cpp). Each section of the case file
// reads as a short list of get()/need() calls.
#include "hybridsph/case.hpp"

#include "config/reader.hpp"
#include "hybridsph/io/fields.hpp"
#include "methods/registry.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace hybridsph {
namespace {

using namespace config;

// --- the sections of a case file --------------------------------------------------------------

const Names kTopKeys{"name",   "dimension", "domain",  "periodic",     "resolution",
                     "kernel", "fluid",     "walls",   "material",     "method",
                     "time",   "output",    "effects", "decomposition"};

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

void read_fluid(const Value& v, Case& c) {
  const int dim = c.dimension;
  auto blocks = v.list("a list of fluid blocks, each a map with at least box: {lo: ..., hi: ...}");
  if (blocks.empty()) v.fail("the scene is empty (no fluid block)", "at least one fluid block");
  double total = 0;
  for (const Value& b : blocks) {
    Map m(b, Names{"box", "velocity", "dx", "density", "pressure", "mass"});
    FluidBlock block;
    Value box_value = m.need("box", "a map {lo: [...], hi: [...]}");
    BoxEntry box = read_box(box_value, dim);
    block.box = box.box;
    if (auto x = m.get("velocity")) block.velocity = x->vector(dim, kVelocityRange);
    if (auto x = m.get("dx")) block.dx = sane_number(*x, above(0), kSpacingRange);
    if (auto x = m.get("density")) block.density = sane_number(*x, above(0), kDensityRange);
    if (auto x = m.get("pressure"))
      block.pressure = x->number(c.method.room->compressible() ? above(0) : kAnyReal);
    if (auto x = m.get("mass")) block.mass = sane_number(*x, above(0), kMassRange);

    // Inside the domain (a relative tolerance forgives rounding in the case file).
    for (int a = 0; a < dim; ++a) {
      double tol = 1e-9 * (c.domain.hi[a] - c.domain.lo[a]);
      std::string axis = std::to_string(a);
      if (block.box.lo[a] < c.domain.lo[a] - tol)
        box.lo.fail("lo[" + axis + "] = " + number_text(block.box.lo[a]) +
                        " lies outside the domain (lo[" + axis +
                        "] = " + number_text(c.domain.lo[a]) + ")",
                    "a box inside the domain " + box_text(c.domain, dim));
      if (block.box.hi[a] > c.domain.hi[a] + tol)
        box.hi.fail("hi[" + axis + "] = " + number_text(block.box.hi[a]) +
                        " lies outside the domain (hi[" + axis +
                        "] = " + number_text(c.domain.hi[a]) + ")",
                    "a box inside the domain " + box_text(c.domain, dim));
    }
    // At least one particle at the block's spacing.
    double dx = block.dx.value_or(c.dx);
    double count = 1;
    for (int a = 0; a < dim; ++a) {
      double width = block.box.hi[a] - block.box.lo[a];
      double n = std::floor(width / dx + 1e-9);
      if (n < 1)
        box_value.fail("the block holds no particle: its width " + number_text(width) + " along " +
                           kAxes[a] + " is less than its spacing dx = " + number_text(dx),
                       "a box at least one spacing wide on every axis");
      count *= n;
    }
    if (count > 1e12)
      box_value.fail(
          "the block would hold " + number_text(count) + " particles at dx = " + number_text(dx),
          "at most 1e12 particles per block (a larger dx)");
    total += count;
    if (total > kMaxParticles)
      box_value.fail("the fluid blocks would hold " + number_text(total) + " particles",
                     "at most 1e12 particles in all (a larger dx)");
    // Blocks must not overlap: their particles would sit on top of each other.
    for (std::size_t k = 0; k < c.fluid.size(); ++k) {
      const Box& other = c.fluid[k].box;
      bool overlap = true;
      for (int a = 0; a < dim; ++a) {
        const double tol = 1e-9 * (c.domain.hi[a] - c.domain.lo[a]);
        overlap =
            overlap && block.box.lo[a] < other.hi[a] - tol && other.lo[a] < block.box.hi[a] - tol;
      }
      if (overlap)
        box_value.fail("this block " + box_text(block.box, dim) + " overlaps fluid[" +
                           std::to_string(k) + "] " + box_text(other, dim),
                       "fluid blocks that do not overlap (their particles would sit on top of "
                       "each other)");
    }
    c.fluid.push_back(block);
  }
}

void read_walls(const Value& v, Case& c) {
  Map m(v, Names{"sides", "layers"});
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
    if (auto s = km.get("support")) c.kernel.support = s->number(above(1));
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
  read_fluid(m.need("fluid", "a list of fluid blocks"), c);
  if (auto w = m.get("walls")) read_walls(*w, c);
  if (auto e = m.get("effects")) read_effects(*e, c);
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
    if (auto x = om.get("interval")) c.output.interval = x->number(at_least(0));
    if (auto x = om.get("checkpoint_interval"))
      c.output.checkpoint_interval = x->number(at_least(0));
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
  std::ifstream in(path, std::ios::binary);
  if (!in) unreadable(std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) unreadable(std::strerror(errno));
  return parse_case_text(text.str(), path, overrides);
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
