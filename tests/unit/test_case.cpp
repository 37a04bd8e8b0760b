// Case-file parser: a good case reads into the expected struct, and every kind of bad input
// throws a CaseError with the right key, line and a one-line message naming both.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "hybridsph/case.hpp"
#include "methods/gas/method.hpp"
#include "methods/hybrid/method.hpp"
#include "methods/pcisph/method.hpp"
#include "methods/registry.hpp"
#include "methods/wcsph/method.hpp"

namespace hybridsph {
namespace {

// Every test edits this case; the lines of its entries are found by text (see line_of), so
// reformatting it does not break the tests.
const std::string kGood = R"(# a dam break
name: dam_break_2d
dimension: 2
domain: {lo: [0, 0], hi: [4, 3]}
resolution: {dx: 0.02}
kernel: {type: wendland_c2, support: 2.5}
fluid:
  - box: {lo: [0, 0], hi: [1, 2]}
    velocity: [0.5, 0]
    density: 998
  - box:
      lo: [2, 0]
      hi: [3, 1]
    dx: 0.01
    pressure: 10
    mass: 0.001
walls: {sides: [x-, x+, y-], layers: 2}
material: {rho0: 1000, viscosity: 1.0e-6}
method:
  type: hybrid
  eps: 0.6
  zeta: 1.0
  alpha: 1.5
  eta: 0.02
  beta1: 1.0
  c0: 20
  v_ref: 2
  clamp: false
time: {end: 2.0, dt: 1.0e-4, cfl: 0.3, max_steps: 1000}
output: {interval: 0.05, fields: [velocity, pressure, clamped]}
effects:
  gravity: [0, -9.81]
  viscosity: {model: artificial, alpha: 0.1}
)";

/// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
int line_of(const std::string& text, const std::string& needle) {
  auto pos = text.find(needle);
  if (pos == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

/// `text` with the first `from` replaced by `to` (which must be there: a typo fails the test).
std::string with(std::string text, const std::string& from, const std::string& to) {
  auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the case";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// Parses and returns the CaseError it must throw, after the checks every message must pass:
/// one line, "error: " first, naming the key and the location.
CaseError error_of(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    parse_case_text(yaml, "case.yaml", overrides);
  } catch (const CaseError& e) {
    std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("error: ", 0), 0u) << what;
    EXPECT_NE(what.find("; expected "), std::string::npos) << what;
    if (!e.key().empty()) {
      EXPECT_NE(what.find(" " + e.key() + ": "), std::string::npos) << what;
    }
    if (e.line() > 0) {
      EXPECT_NE(what.find("case.yaml:" + std::to_string(e.line()) + ": "), std::string::npos)
          << what;
    }
    return e;
  }
  ADD_FAILURE() << "no CaseError thrown";
  return CaseError("", -1, "");
}

/// Expects a CaseError at `key` and `line` whose message contains `text`.
void expect_error(const std::string& yaml, const std::string& key, int line,
                  const std::string& text, const std::vector<std::string>& overrides = {}) {
  CaseError e = error_of(yaml, overrides);
  EXPECT_EQ(e.key(), key) << e.what();
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
      << "message lacks '" << text << "': " << e.what();
}

// --- good input ---------------------------------------------------------------------------

TEST(CaseParse, GoodCaseReadsEveryEntry) {
  Case c = parse_case_text(kGood, "cases/dam.yaml");
  EXPECT_EQ(c.name, "dam_break_2d");
  EXPECT_EQ(c.source, "cases/dam.yaml");
  EXPECT_EQ(c.dimension, 2);
  EXPECT_EQ(c.domain.lo, (Real3{0, 0, 0}));
  EXPECT_EQ(c.domain.hi, (Real3{4, 3, 0}));
  EXPECT_EQ(c.periodic, (std::array<bool, 3>{false, false, false}));
  EXPECT_DOUBLE_EQ(c.dx, 0.02);
  EXPECT_EQ(c.kernel.kind, KernelKind::WendlandC2);
  EXPECT_DOUBLE_EQ(c.kernel.support, 2.5);

  ASSERT_EQ(c.fluid.size(), 2u);
  EXPECT_EQ(c.fluid[0].box.hi, (Real3{1, 2, 0}));
  EXPECT_EQ(c.fluid[0].velocity, (Real3{0.5, 0, 0}));
  EXPECT_EQ(c.fluid[0].density, 998.0);
  EXPECT_FALSE(c.fluid[0].dx.has_value());
  EXPECT_FALSE(c.fluid[0].pressure.has_value());
  EXPECT_FALSE(c.fluid[0].mass.has_value());
  EXPECT_EQ(c.fluid[1].box.lo, (Real3{2, 0, 0}));
  EXPECT_EQ(c.fluid[1].box.hi, (Real3{3, 1, 0}));
  EXPECT_EQ(c.fluid[1].velocity, (Real3{0, 0, 0}));
  EXPECT_EQ(c.fluid[1].dx, 0.01);
  EXPECT_EQ(c.fluid[1].pressure, 10.0);
  EXPECT_EQ(c.fluid[1].mass, 0.001);
  EXPECT_FALSE(c.fluid[1].density.has_value());

  EXPECT_EQ(c.walls.sides, (std::array<bool, 6>{true, true, true, false, false, false}));
  EXPECT_EQ(c.walls.layers, 2);
  EXPECT_DOUBLE_EQ(c.material.rho0, 1000);
  EXPECT_DOUBLE_EQ(c.material.viscosity, 1e-6);

  EXPECT_EQ(c.method.type, "hybrid");
  const HybridParams& h = c.method.get<HybridParams>();
  EXPECT_DOUBLE_EQ(h.eps, 0.6);
  EXPECT_DOUBLE_EQ(h.zeta, 1.0);
  EXPECT_DOUBLE_EQ(h.alpha, 1.5);
  EXPECT_DOUBLE_EQ(h.eta, 0.02);
  EXPECT_DOUBLE_EQ(h.beta1, 1.0);
  EXPECT_DOUBLE_EQ(h.c0, 20);
  EXPECT_DOUBLE_EQ(h.v_ref, 2);
  EXPECT_FALSE(h.clamp);

  EXPECT_DOUBLE_EQ(c.time.end, 2.0);
  EXPECT_EQ(c.time.dt, 1e-4);
  EXPECT_DOUBLE_EQ(c.time.cfl, 0.3);
  EXPECT_EQ(c.time.max_steps, 1000);
  EXPECT_DOUBLE_EQ(c.output.interval, 0.05);
  EXPECT_EQ(c.output.fields, (std::vector<std::string>{"velocity", "pressure", "clamped"}));
  ASSERT_TRUE(c.effects.gravity.has_value());
  EXPECT_EQ(*c.effects.gravity, (Real3{0, -9.81, 0}));
  ASSERT_TRUE(c.effects.viscosity.has_value());
  EXPECT_EQ(c.effects.viscosity->model, Effects::Viscosity::Model::Artificial);
  EXPECT_DOUBLE_EQ(c.effects.viscosity->alpha, 0.1);
  EXPECT_TRUE(c.warnings.empty());
}

const std::string kMinimal = R"(dimension: 1
domain: {lo: [0], hi: [1]}
resolution: {dx: 0.1}
fluid: [{box: {lo: [0], hi: [0.5]}}]
method: {type: wcsph}
time: {end: 0.1}
)";

TEST(CaseParse, MinimalCaseGetsDefaults) {
  Case c = parse_case_text(kMinimal, "some/dir/shock_tube.yaml");
  EXPECT_EQ(c.name, "shock_tube");  // the file stem
  EXPECT_EQ(c.dimension, 1);
  EXPECT_EQ(c.domain.hi, (Real3{1, 0, 0}));
  EXPECT_EQ(c.kernel.kind, KernelKind::Cubic);
  EXPECT_DOUBLE_EQ(c.kernel.support, 2.0);
  EXPECT_FALSE(c.walls.any());
  EXPECT_EQ(c.walls.layers, 0);  // as thick as the support needs (wall_layers)
  EXPECT_DOUBLE_EQ(c.material.rho0, 1000);
  EXPECT_EQ(c.method.type, "wcsph");
  EXPECT_DOUBLE_EQ(c.method.get<WcsphParams>().gamma, 7.0);
  EXPECT_TRUE(c.method.get<WcsphParams>().clamp_negative_pressure);
  EXPECT_FALSE(c.time.dt.has_value());
  EXPECT_DOUBLE_EQ(c.time.cfl, 0.25);
  EXPECT_EQ(c.time.max_steps, 0);
  EXPECT_DOUBLE_EQ(c.output.interval, 0.0);
  EXPECT_EQ(c.output.fields, (std::vector<std::string>{"velocity", "density", "pressure"}));
  EXPECT_FALSE(c.effects.gravity.has_value());
  EXPECT_FALSE(c.effects.viscosity.has_value());
}

TEST(CaseParse, KernelSupportDefaultsPerType) {
  auto support = [](const std::string& type) {
    return parse_case_text(kMinimal + "kernel: {type: " + type + "}\n", "k.yaml").kernel.support;
  };
  EXPECT_DOUBLE_EQ(support("cubic"), 2.0);
  EXPECT_DOUBLE_EQ(support("quintic"), 3.0);
  EXPECT_DOUBLE_EQ(support("wendland_c2"), 2.0);
}

TEST(CaseParse, MethodParametersOfEachType) {
  Case w = parse_case_text(with(kMinimal, "{type: wcsph}",
                                "{type: wcsph, c0: 30, gamma: 1, v_ref: 3, "
                                "clamp_negative_pressure: false}"),
                           "w.yaml");
  EXPECT_DOUBLE_EQ(w.method.get<WcsphParams>().c0, 30);
  EXPECT_DOUBLE_EQ(w.method.get<WcsphParams>().gamma, 1);
  EXPECT_DOUBLE_EQ(w.method.get<WcsphParams>().v_ref, 3);
  EXPECT_FALSE(w.method.get<WcsphParams>().clamp_negative_pressure);

  Case p = parse_case_text(with(kMinimal, "{type: wcsph}",
                                "{type: pcisph, density_error: 0.001, min_iterations: 2, "
                                "max_iterations: 2}"),
                           "p.yaml");
  EXPECT_EQ(p.method.type, "pcisph");
  EXPECT_DOUBLE_EQ(p.method.get<PcisphParams>().density_error, 0.001);
  EXPECT_EQ(p.method.get<PcisphParams>().min_iterations, 2);
  EXPECT_EQ(p.method.get<PcisphParams>().max_iterations, 2);

  Case g = parse_case_text(with(kMinimal, "{type: wcsph}",
                                "{type: gas, flavour: hybrid, gamma: 1.4, av_alpha: 0.5, "
                                "av_beta: 1, av_switch: no, conductivity: 0}"),
                           "g.yaml");
  EXPECT_EQ(g.method.type, "gas");
  EXPECT_EQ(g.method.get<GasParams>().flavour, GasFlavour::Hybrid);
  EXPECT_DOUBLE_EQ(g.method.get<GasParams>().av_alpha, 0.5);
  EXPECT_DOUBLE_EQ(g.method.get<GasParams>().av_beta, 1);
  EXPECT_EQ(g.method.get<GasParams>().av_switch, GasAvSwitch::None);
  EXPECT_DOUBLE_EQ(g.method.get<GasParams>().conductivity, 0);
}

TEST(CaseParse, PeriodicAxesAndThreeDimensions) {
  const std::string yaml = R"(dimension: 3
domain: {lo: [0, 0, 0], hi: [1, 1, 1]}
periodic: [x, z]
resolution: {dx: 0.1}
fluid: [{box: {lo: [0, 0, 0], hi: [1, 0.5, 1]}, velocity: [1, 2, 3]}]
walls: {sides: [y-, y+]}
method: {type: wcsph}
time: {end: 1}
effects: {gravity: [0, -9.81, 0], viscosity: {model: laminar}}
)";
  Case c = parse_case_text(yaml, "p.yaml");
  EXPECT_EQ(c.periodic, (std::array<bool, 3>{true, false, true}));
  EXPECT_EQ(c.walls.sides, (std::array<bool, 6>{false, false, true, true, false, false}));
  EXPECT_EQ(c.fluid[0].velocity, (Real3{1, 2, 3}));
  EXPECT_EQ(c.effects.viscosity->model, Effects::Viscosity::Model::Laminar);
}

// --- 1. unknown keys -----------------------------------------------------------------------

TEST(CaseErrors, UnknownTopLevelKeySuggestsNearest) {
  std::string yaml = with(kGood, "dimension: 2", "dimention: 2");
  expect_error(yaml, "dimention", line_of(yaml, "dimention"), "did you mean 'dimension'?");
}

TEST(CaseErrors, UnknownKeyInsideFluidBlock) {
  std::string yaml = with(kGood, "    density: 998", "    desnity: 998");
  expect_error(yaml, "fluid[0].desnity", line_of(yaml, "desnity"), "did you mean 'density'?");
}

TEST(CaseErrors, UnknownNestedKeyInFlowMap) {
  std::string yaml = with(kGood, "{end: 2.0,", "{ned: 2.0,");
  expect_error(yaml, "time.ned", line_of(yaml, "time:"), "did you mean 'end'?");
}

TEST(CaseErrors, MethodParameterOfAnotherMethodType) {
  std::string yaml = with(kGood, "type: hybrid", "type: wcsph");
  CaseError e = error_of(yaml);
  EXPECT_EQ(e.key(), "method.eps");
  EXPECT_EQ(e.line(), line_of(yaml, "eps:"));
  EXPECT_NE(std::string(e.what()).find("for method type wcsph"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("parameter of method type hybrid"), std::string::npos)
      << e.what();
}

TEST(CaseErrors, UnknownKeyFarFromAnyGetsNoSuggestion) {
  std::string yaml = kGood + "colour: blue\n";
  CaseError e = error_of(yaml);
  EXPECT_EQ(e.key(), "colour");
  EXPECT_EQ(e.line(), line_of(yaml, "colour"));
  EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
}

TEST(CaseErrors, NoAlphaForLaminarViscosity) {
  std::string yaml = with(kGood, "model: artificial", "model: laminar");
  expect_error(yaml, "effects.viscosity.alpha", line_of(yaml, "model: laminar"),
               "alpha applies to models artificial and damped");
}

TEST(CaseParse, DampedViscosityTakesAlpha) {
  const Case c = parse_case_text(with(kGood, "model: artificial", "model: damped"), "case.yaml");
  ASSERT_TRUE(c.effects.viscosity.has_value());
  EXPECT_EQ(c.effects.viscosity->model, Effects::Viscosity::Model::Damped);
}

TEST(CaseErrors, DuplicateKey) {
  std::string yaml = kGood + "dimension: 3\n";
  expect_error(yaml, "dimension", line_of(yaml, "dimension: 3"), "duplicate key");
}

// --- 2. wrong types ------------------------------------------------------------------------

TEST(CaseErrors, StringWhereNumberExpected) {
  std::string yaml = with(kGood, "dx: 0.02", "dx: fine");
  expect_error(yaml, "resolution.dx", line_of(yaml, "dx: fine"),
               "got 'fine'; expected a number > 0");
}

TEST(CaseErrors, QuotedNumberIsAString) {
  std::string yaml = with(kGood, "rho0: 1000", "rho0: \"1000\"");
  expect_error(yaml, "material.rho0", line_of(yaml, "rho0:"), "quoted string");
}

TEST(CaseErrors, ScalarWhereListExpected) {
  std::string yaml = with(kGood, "gravity: [0, -9.81]", "gravity: -9.81");
  expect_error(yaml, "effects.gravity", line_of(yaml, "gravity:"), "expected a list of 2 numbers");
}

TEST(CaseErrors, ListOfWrongLength) {
  std::string yaml = with(kGood, "velocity: [0.5, 0]", "velocity: [0.5, 0, 0]");
  expect_error(yaml, "fluid[0].velocity", line_of(yaml, "velocity:"),
               "got a list of 3 items; expected a list of 2 numbers");
}

TEST(CaseErrors, ListElementOfWrongType) {
  std::string yaml = with(kGood, "      hi: [3, 1]", "      hi:\n        - 3\n        - one");
  expect_error(yaml, "fluid[1].box.hi[1]", line_of(yaml, "- one"), "got 'one'");
}

TEST(CaseErrors, MapWhereScalarExpectedAndBadBoolean) {
  std::string yaml = with(kGood, "type: hybrid", "type: {name: hybrid}");
  expect_error(yaml, "method.type", line_of(yaml, "type: {name"), "got a map");
  yaml = with(kGood, "clamp: false", "clamp: maybe");
  expect_error(yaml, "method.clamp", line_of(yaml, "clamp:"), "expected true or false");
}

TEST(CaseErrors, NonIntegerDimension) {
  std::string yaml = with(kGood, "dimension: 2", "dimension: 2.5");
  expect_error(yaml, "dimension", line_of(yaml, "dimension"), "expected an integer 1, 2 or 3");
}

TEST(CaseErrors, UnknownChoiceSuggestsNearest) {
  std::string yaml = with(kGood, "type: wendland_c2", "type: wendland");
  expect_error(yaml, "kernel.type", line_of(yaml, "kernel:"), "did you mean 'wendland_c2'?");
  yaml = with(kGood, "[velocity, pressure, clamped]", "[velocity, presure]");
  expect_error(yaml, "output.fields[1]", line_of(yaml, "presure"), "did you mean 'pressure'?");
}

// --- 3. values out of range ------------------------------------------------------------------

TEST(CaseErrors, ValuesOutOfRange) {
  struct Bad {
    std::string from, to, key, expected;
  };
  const std::vector<Bad> cases{
      {"dx: 0.02", "dx: 0", "resolution.dx", "a number > 0"},
      {"dx: 0.01", "dx: -0.01", "fluid[1].dx", "a number > 0"},
      {"cfl: 0.3", "cfl: 1.5", "time.cfl", "a number in (0, 1]"},
      {"end: 2.0", "end: 0", "time.end", "a number > 0"},
      {"dimension: 2", "dimension: 4", "dimension", "an integer 1, 2 or 3"},
      {"support: 2.5", "support: 1", "kernel.support", "a number in (1, 10]"},
      {"support: 2.5", "support: 1e4", "kernel.support", "a number in (1, 10]"},
      {"layers: 2", "layers: 0", "walls.layers", "an integer >= 1"},
      {"rho0: 1000", "rho0: -1", "material.rho0", "a number > 0"},
      {"viscosity: 1.0e-6", "viscosity: -1", "material.viscosity", "a number >= 0"},
      {"eps: 0.6", "eps: 0", "method.eps", "a number > 0"},
      {"zeta: 1.0", "zeta: -1", "method.zeta", "a number > 0"},
      {"eta: 0.02", "eta: 1.5", "method.eta", "a number in (0, 1)"},
      {"beta1: 1.0", "beta1: 7", "method.beta1", "a number in [0, 6]"},
      {"interval: 0.05", "interval: -1", "output.interval", "a number >= 0"},
      {"max_steps: 1000", "max_steps: -1", "time.max_steps", "an integer >= 0"},
      {"density: 998", "density: 0", "fluid[0].density", "a number > 0"},
      {"dt: 1.0e-4", "dt: .inf", "time.dt", "a number > 0"},
  };
  for (const Bad& b : cases) {
    SCOPED_TRACE(b.to);
    std::string yaml = with(kGood, b.from, b.to);
    expect_error(yaml, b.key, line_of(yaml, b.to), "expected " + b.expected);
  }
}

TEST(CaseErrors, PcisphMaxBelowMinIterations) {
  std::string yaml =
      with(kMinimal, "{type: wcsph}", "{type: pcisph, min_iterations: 5, max_iterations: 4}");
  expect_error(yaml, "method.max_iterations", line_of(yaml, "method:"),
               "expected an integer >= min_iterations (5)");
}

TEST(CaseErrors, AxesAndSidesWithinTheDimension) {
  std::string yaml = kGood + "periodic: [z]\n";
  expect_error(yaml, "periodic[0]", line_of(yaml, "periodic"), "expected x or y (dimension 2)");
  yaml = with(kGood, "[x-, x+, y-]", "[x-, z+]");
  expect_error(yaml, "walls.sides[1]", line_of(yaml, "walls:"), "got 'z+'");
}

TEST(CaseErrors, WallOnPeriodicAxis) {
  std::string yaml = kGood + "periodic: [x]\n";
  expect_error(yaml, "walls.sides[0]", line_of(yaml, "walls:"), "periodic axis x");
}

// --- 4. boxes --------------------------------------------------------------------------------

TEST(CaseErrors, FluidBlockOutsideDomain) {
  std::string yaml = with(kGood, "      hi: [3, 1]", "      hi: [3, 3.5]");
  CaseError e = error_of(yaml);
  EXPECT_EQ(e.key(), "fluid[1].box.hi");
  EXPECT_EQ(e.line(), line_of(yaml, "hi: [3, 3.5]"));
  EXPECT_NE(std::string(e.what()).find("outside the domain"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("[0, 4] x [0, 3]"), std::string::npos) << e.what();

  yaml = with(kGood, "box: {lo: [0, 0]", "box: {lo: [-1, 0]");
  expect_error(yaml, "fluid[0].box.lo", line_of(yaml, "lo: [-1, 0]"), "outside the domain");
}

TEST(CaseErrors, BoxWithHiNotAboveLo) {
  std::string yaml = with(kGood, "hi: [1, 2]}", "hi: [1, 0]}");
  expect_error(yaml, "fluid[0].box.hi", line_of(yaml, "hi: [1, 0]"),
               "hi[1] = 0 is not above lo[1] = 0");
  yaml = with(kGood, "hi: [4, 3]}", "hi: [0, 3]}");
  expect_error(yaml, "domain.hi", line_of(yaml, "domain:"), "expected hi > lo on every axis");
}

// --- 5. empty scene --------------------------------------------------------------------------

TEST(CaseErrors, NoFluidBlock) {
  std::string yaml = with(kMinimal, "fluid: [{box: {lo: [0], hi: [0.5]}}]", "fluid: []");
  expect_error(yaml, "fluid", line_of(yaml, "fluid"), "the scene is empty");
}

TEST(CaseErrors, BlockHoldingNoParticle) {
  // 0.015 wide at dx = 0.02: no lattice site fits.
  std::string yaml = with(kGood, "hi: [1, 2]}", "hi: [0.015, 2]}");
  expect_error(yaml, "fluid[0].box", line_of(yaml, "hi: [0.015"), "holds no particle");
  // The block's own spacing counts: 0.015 is enough at dx = 0.01.
  yaml = with(kGood, "    density: 998", "    dx: 0.01");
  EXPECT_NO_THROW(parse_case_text(with(yaml, "hi: [1, 2]}", "hi: [0.015, 2]}"), "x.yaml"));
}

// --- 6. unreadable files ---------------------------------------------------------------------

class CaseFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hybridsph_test_case_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::filesystem::permissions(dir_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add);
    std::filesystem::remove_all(dir_);
  }
  std::string write(const std::string& name, const std::string& text) {
    auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  static CaseError file_error(const std::string& path) {
    try {
      parse_case(path);
    } catch (const CaseError& e) {
      return e;
    }
    ADD_FAILURE() << "no CaseError for " << path;
    return CaseError("", -1, "");
  }
  std::filesystem::path dir_;
};

TEST_F(CaseFiles, ReadsAFileAndNamesItInMessages) {
  std::string path = write("good.yaml", kGood);
  EXPECT_EQ(parse_case(path).name, "dam_break_2d");
  std::string bad = write("bad.yaml", with(kGood, "end: 2.0", "end: -2"));
  CaseError e = file_error(bad);
  EXPECT_EQ(e.key(), "time.end");
  EXPECT_NE(std::string(e.what()).find("error: " + bad + ":" + std::to_string(e.line()) + ": "),
            std::string::npos)
      << e.what();
}

TEST_F(CaseFiles, MissingFile) {
  std::string path = (dir_ / "nothere.yaml").string();
  CaseError e = file_error(path);
  EXPECT_EQ(e.key(), "");
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(std::string(e.what()), "error: " + path +
                                       ": cannot read the case file: no such file; expected the "
                                       "path of a readable YAML case file");
}

TEST_F(CaseFiles, Directory) {
  CaseError e = file_error(dir_.string());
  EXPECT_EQ(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find(dir_.string() + ": cannot read the case file: it is a "
                                                       "directory"),
            std::string::npos)
      << e.what();
}

TEST_F(CaseFiles, NoPermission) {
  std::string path = write("secret.yaml", kGood);
  std::filesystem::permissions(path, std::filesystem::perms::none);
  const std::string expected = path + ": cannot read the case file: Permission denied";
  if (!std::ifstream(path).good()) {
    CaseError e = file_error(path);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    return;
  }
  // Root reads any file: check the same in a child that drops to user and group "nobody".
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int code = 3;
    if (setgid(65534) == 0 && setuid(65534) == 0) {
      try {
        parse_case(path);
        code = 1;  // read although it must not be
      } catch (const CaseError& e) {
        code = e.line() == 0 && std::string(e.what()).find(expected) != std::string::npos ? 0 : 2;
      }
    }
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "1: the file was read; 2: wrong message; 3: could not drop privileges";
}

TEST_F(CaseFiles, EmptyFile) {
  std::string path = write("empty.yaml", "# nothing here\n");
  CaseError e = file_error(path);
  EXPECT_NE(std::string(e.what()).find("the case file is empty"), std::string::npos) << e.what();
}

// --- 7. malformed YAML -----------------------------------------------------------------------

TEST(CaseErrors, UnclosedFlowListReportsParserLine) {
  std::string yaml = with(kGood, "domain: {lo: [0, 0], hi: [4, 3]}", "domain: {lo: [0, 0, hi: 1}");
  CaseError e = error_of(yaml);
  EXPECT_EQ(e.key(), "");
  EXPECT_EQ(e.line(), line_of(yaml, "domain:"));
  EXPECT_NE(std::string(e.what()).find("invalid YAML"), std::string::npos) << e.what();
}

TEST(CaseErrors, BadIndentationReportsParserLine) {
  std::string yaml = with(kGood, "  eps: 0.6\n", "  eps: 0.6\n zeta2: 1\n");
  CaseError e = error_of(yaml);
  EXPECT_EQ(e.line(), line_of(yaml, "zeta2"));
  EXPECT_NE(std::string(e.what()).find("invalid YAML"), std::string::npos) << e.what();
}

TEST(CaseErrors, TopLevelNotAMapAndSeveralDocuments) {
  expect_error("- 1\n- 2\n", "", 1, "got a list of 2 items; expected a map of case settings");
  std::string yaml = kGood + "---\nname: second\n";
  expect_error(yaml, "", line_of(yaml, "name: second"), "2 YAML documents");
}

// --- 8. missing required keys ----------------------------------------------------------------

TEST(CaseErrors, MissingTopLevelKeyNamesRootLine) {
  std::string yaml = with(kGood, "time: {end: 2.0, dt: 1.0e-4, cfl: 0.3, max_steps: 1000}\n", "");
  expect_error(yaml, "time", line_of(yaml, "name:"), "required key is missing");
}

TEST(CaseErrors, MissingNestedKeyNamesParentLine) {
  std::string yaml = with(kGood, "end: 2.0, ", "");
  expect_error(yaml, "time.end", line_of(yaml, "time:"), "required key is missing");
  yaml = with(kGood, "  type: hybrid\n", "");
  expect_error(yaml, "method.type", line_of(yaml, "method:"),
               "expected one of wcsph, pcisph, dfsph, hybrid, gas");
}

TEST(CaseErrors, MissingKeyInSecondFluidBlock) {
  std::string yaml =
      with(kGood, "  - box:\n      lo: [2, 0]\n      hi: [3, 1]\n    dx: 0.01\n", "  - dx: 0.01\n");
  expect_error(yaml, "fluid[1].box", line_of(yaml, "- dx: 0.01"), "required key is missing");
}

// --- --set overrides -------------------------------------------------------------------------

TEST(CaseOverrides, ReplaceAddAndAppend) {
  Case c = parse_case_text(
      kGood, "case.yaml",
      {"time.end=0.5", "method.type=hybrid", "fluid[0].velocity=[1,0]", "effects.gravity=[0,-1]",
       "fluid[2]={box: {lo: [3, 2], hi: [4, 3]}}", "output.fields=[mass]", "time.dt=2e-4"});
  EXPECT_DOUBLE_EQ(c.time.end, 0.5);
  EXPECT_EQ(c.time.dt, 2e-4);
  EXPECT_EQ(c.fluid[0].velocity, (Real3{1, 0, 0}));
  EXPECT_EQ(*c.effects.gravity, (Real3{0, -1, 0}));
  ASSERT_EQ(c.fluid.size(), 3u);
  EXPECT_EQ(c.fluid[2].box.lo, (Real3{3, 2, 0}));
  EXPECT_EQ(c.output.fields, (std::vector<std::string>{"mass"}));
}

TEST(CaseOverrides, CreateMissingSectionsAndSwitchMethod) {
  Case c = parse_case_text(kMinimal, "m.yaml",
                           {"method.type=pcisph", "effects.gravity=[-1]", "walls.sides=[x-]"});
  EXPECT_EQ(c.method.type, "pcisph");
  EXPECT_EQ(*c.effects.gravity, (Real3{-1, 0, 0}));
  EXPECT_TRUE(c.walls.sides[0]);
  // A later override wins.
  EXPECT_DOUBLE_EQ(parse_case_text(kMinimal, "m.yaml", {"time.end=1", "time.end=2"}).time.end, 2);
}

TEST(CaseOverrides, BadValueIsReportedAtTheOverride) {
  CaseError e = error_of(kGood, {"time.end=-1"});
  EXPECT_EQ(e.key(), "time.end");
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(std::string(e.what()),
            "error: --set time.end: time.end: got -1; expected a number > 0");
}

TEST(CaseOverrides, UnknownKeyIsAnError) {
  CaseError e = error_of(kGood, {"time.ned=1"});
  EXPECT_EQ(e.key(), "time.ned");
  EXPECT_EQ(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find("error: --set time.ned: time.ned: unknown key 'ned' (did "
                                       "you mean 'end'?)"),
            std::string::npos)
      << e.what();
  e = error_of(kGood, {"effect.gravity=[0, 1]"});  // a new map at the top level
  EXPECT_EQ(e.key(), "effect");
  EXPECT_NE(std::string(e.what()).find("--set effect.gravity: effect: unknown key"),
            std::string::npos)
      << e.what();
}

TEST(CaseOverrides, MissingKeyInABlockTheOverrideCreated) {
  CaseError e = error_of(kGood, {"fluid[2].velocity=[1, 0]"});
  EXPECT_EQ(e.key(), "fluid[2].box");
  EXPECT_NE(std::string(e.what()).find("--set fluid[2].velocity: fluid[2].box: required key"),
            std::string::npos)
      << e.what();
}

TEST(CaseOverrides, OverrideThatEmptiesABlockIsNamed) {
  CaseError e = error_of(kGood, {"resolution.dx=5"});
  EXPECT_EQ(e.key(), "fluid[0].box");  // the block is at fault, the file line is where it is
  EXPECT_EQ(e.line(), line_of(kGood, "box: {lo: [0, 0]"));
  e = error_of(kGood, {"fluid[0].box.hi=[0.01, 1]"});
  EXPECT_EQ(e.key(), "fluid[0].box");  // here the override itself made the block empty
  EXPECT_NE(std::string(e.what()).find("--set fluid[0].box.hi: fluid[0].box: "), std::string::npos)
      << e.what();
}

TEST(CaseOverrides, MalformedOverrides) {
  struct Bad {
    std::string arg, key, text;
  };
  const std::vector<Bad> cases{
      {"time.end", "time.end", "malformed override"},
      {"=1", "", "malformed override"},
      {"time..end=1", "time..end", "malformed override"},
      {"time.end=[1,", "time.end", "not valid YAML"},
      {"time.end.x=1", "time.end.x", "time.end is '2.0', not a map"},
      {"fluid[5]={}", "fluid[5]", "index 5 is past the end of fluid"},
      {"time[0]=1", "time[0]", "time is a map, not a list"},
  };
  for (const Bad& b : cases) {
    SCOPED_TRACE(b.arg);
    CaseError e = error_of(kGood, {b.arg});
    EXPECT_EQ(e.key(), b.key);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find(b.text), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("error: --set ", 0), 0u) << e.what();
  }
}

// --- warnings --------------------------------------------------------------------------------

TEST(CaseWarnings, HybridParametersOutsideStableRange) {
  std::string yaml = with(with(with(kGood, "eps: 0.6", "eps: 0.2"), "zeta: 1.0", "zeta: 2.5"),
                          "alpha: 1.5", "alpha: 0.5");
  Case c = parse_case_text(yaml, "case.yaml");
  ASSERT_EQ(c.warnings.size(), 3u);
  EXPECT_EQ(c.warnings[0], "warning: case.yaml:" + std::to_string(line_of(yaml, "eps:")) +
                               ": method.eps: 0.2 lies outside the paper's stable range; "
                               "recommended eps >= 0.3");
  EXPECT_NE(c.warnings[1].find("method.zeta: 2.5"), std::string::npos) << c.warnings[1];
  EXPECT_NE(c.warnings[1].find("in [0.5, 2]"), std::string::npos) << c.warnings[1];
  EXPECT_NE(c.warnings[2].find("method.alpha: 0.5"), std::string::npos) << c.warnings[2];
  EXPECT_NE(c.warnings[2].find("in [0.8, 2.25]"), std::string::npos) << c.warnings[2];
  // The values are kept as given.
  EXPECT_DOUBLE_EQ(c.method.get<HybridParams>().eps, 0.2);
  // Stable-range edges are fine; a warning from --set names the override.
  Case edges = parse_case_text(kGood, "case.yaml",
                               {"method.eps=0.3", "method.zeta=2.0", "method.alpha=0.8"});
  EXPECT_TRUE(edges.warnings.empty());
  Case set = parse_case_text(kGood, "case.yaml", {"method.alpha=3"});
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_EQ(set.warnings[0].rfind("warning: --set method.alpha: method.alpha: 3 ", 0), 0u)
      << set.warnings[0];
}

// --- the names the rest of the code prints -----------------------------------------------------

TEST(CaseNames, ToString) {
  EXPECT_STREQ(to_string(KernelKind::Cubic), "cubic");
  EXPECT_STREQ(to_string(KernelKind::Quintic), "quintic");
  EXPECT_STREQ(to_string(KernelKind::WendlandC2), "wendland_c2");
}

// --- the documentation's examples parse ----------------------------------------------------------

TEST(CaseDocs, ExamplesInCaseFileReferenceParse) {
  std::ifstream in(std::string(HYBRIDSPH_SOURCE_DIR) + "/docs/case-file.md");
  if (!in) GTEST_SKIP() << "docs/case-file.md not found";
  std::stringstream text;
  text << in.rdbuf();
  // Fenced ```yaml blocks whose first line is "# example: NAME" are complete cases.
  std::regex block("```yaml\n(# example: ([a-z0-9_]+)\n[^`]*)```");
  int found = 0;
  const std::string doc = text.str();
  for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator();
       ++it) {
    ++found;
    SCOPED_TRACE((*it)[2].str());
    EXPECT_NO_THROW({
      try {
        parse_case_text((*it)[1].str(), (*it)[2].str() + ".yaml");
      } catch (const CaseError& e) {
        ADD_FAILURE() << e.what();
        throw;
      }
    });
  }
  EXPECT_GE(found, 1);
}

// --- the method registry -------------------------------------------------------------------------

TEST(MethodRegistry, UnknownMethodIsRefusedWithTheKnownOnes) {
  const std::string yaml = with(kMinimal, "{type: wcsph}", "{type: sph}");
  CaseError e = error_of(yaml);
  EXPECT_EQ(e.key(), "method.type");
  EXPECT_EQ(e.line(), line_of(yaml, "method:"));
  const std::string what = e.what();
  EXPECT_NE(what.find("got 'sph'"), std::string::npos) << what;
  // Every registered method is offered, so a new room is listed without touching the schema.
  for (const auto& name : method_names())
    EXPECT_NE(what.find(name), std::string::npos) << name << " missing from: " << what;
}

TEST(MethodRegistry, EachRoomIsFoundByItsNameAndReadsItsOwnParameters) {
  std::vector<std::string> seen;
  for (const MethodRoom* room : methods()) {
    const std::string name = room->name();
    EXPECT_EQ(find_method(name), room);
    EXPECT_EQ(std::count(seen.begin(), seen.end(), name), 0) << name << " registered twice";
    seen.push_back(name);
    const auto keys = room->keys();
    EXPECT_EQ(std::count(keys.begin(), keys.end(), "type"), 0) << name;
    // The method's defaults parse and resolve (its room supplies v_ref and c0).
    // (a gas needs a positive pressure in its fluid block)
    const std::string yaml = with(with(kMinimal, "{type: wcsph}", "{type: " + name + "}"),
                                  "hi: [0.5]}}", "hi: [0.5]}, pressure: 1}");
    const Case c = parse_case_text(yaml, name + ".yaml");
    EXPECT_EQ(c.method.room, room);
    EXPECT_EQ(c.method.type, name);
  }
  EXPECT_EQ(find_method("sph"), nullptr);
}

// --- decomposition ---------------------------------------------------------------------------

TEST(CaseParse, DecompositionDefaultsToSlabsAndReadsMetis) {
  EXPECT_EQ(parse_case_text(kMinimal, "m.yaml").decomposition.type, DecompositionSpec::Type::Slabs);
  const Case c =
      parse_case_text(kMinimal + "decomposition: {type: metis, imbalance: 1.2}\n", "m.yaml");
  EXPECT_EQ(c.decomposition.type, DecompositionSpec::Type::Metis);
  EXPECT_DOUBLE_EQ(c.decomposition.imbalance, 1.2);
}

TEST(CaseErrors, DecompositionTypeAndBound) {
  std::string yaml = kMinimal + "decomposition: {type: parmetis}\n";
  expect_error(yaml, "decomposition.type", line_of(yaml, "decomposition:"), "metis");
  yaml = kMinimal + "decomposition: {imbalance: 0.9}\n";
  expect_error(yaml, "decomposition.imbalance", line_of(yaml, "decomposition:"), "> 1");
}

}  // namespace
}  // namespace hybridsph

namespace hybridsph {
namespace {

// Errors found after parsing (when the phases are built) still name the key and its line:
// the entry's own line when the file gives it, else the nearest enclosing entry's.
TEST(CaseLocations, LaterErrorsNameKeyAndLine) {
  const std::string yaml =
      "dimension: 1\n"
      "domain: {lo: [0], hi: [1]}\n"
      "resolution: {dx: 0.01}\n"
      "fluid: [{box: {lo: [0], hi: [1]}, pressure: 1, density: 1}]\n"
      "method:\n"
      "  type: gas\n"
      "  av_switch: true\n"
      "time: {end: 0.1}\n";
  const Case c = parse_case_text(yaml, "late.yaml");
  const CaseError own = c.error("method.av_switch", "not implemented", "false");
  EXPECT_EQ(own.line(), 7);
  EXPECT_STREQ(own.what(), "error: late.yaml:7: method.av_switch: not implemented; expected false");
  const CaseError parent = c.error("method.gamma", "too small", "> 1");
  EXPECT_EQ(parent.line(), 5);  // gamma is not in the file: the method map's line
  const Case o = parse_case_text(yaml, "late.yaml", {"method.av_switch=false"});
  EXPECT_NE(
      std::string(o.error("method.av_switch", "x", "y").what()).find("--set method.av_switch"),
      std::string::npos);
}

}  // namespace
}  // namespace hybridsph
