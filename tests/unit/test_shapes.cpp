// Shapes, the scene's lattice and the hydrostatic start (issue 10).
//   ShapeVolume.*: each shape's particle count times dx^D against its exact volume. The
//     lattice puts a particle at a site when the site is inside the shape: only the cells cut by
//     the surface differ from the exact volume, each by at most one cell (dx^D), and a cut
//     cell's site lies within sqrt(D) dx / 2 of the surface, so |N dx^D - V| <= S sqrt(D) dx
//     (S the surface: perimeter in 2D, area in 3D), i.e. a relative error ~ S dx / V that falls
//     like dx. The measured errors are printed; they are much smaller (the cut cells' errors
//     have both signs).
//   Seam: two adjacent blocks give exactly the particles of one block of their union, and no
//     pair is closer than the lattice's nearest distance.
//   Hydrostatic: the seeds' pressure is rho0 g (H - y) exactly and their density Tait's inverse;
//     at t = 0 of a WCSPH run (pressure from summation density and the EOS) the bottom
//     pressure is within 1 % of rho0 g H.
//   Import: CSV and HDF5 particles come back as written; a snapshot's fluid/position and
//     fluid/velocity re-import as the scene that wrote them.
//   Errors: bad shape keys give one-line messages naming the key.
#include "geometry/shapes.hpp"
#include "hybridsph/io/reader.hpp"
#include "hybridsph/scene.hpp"
#include "hybridsph/simulation.hpp"
#include "support/run_support.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace hybridsph {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string header(int dim, const std::string& lo, const std::string& hi, double dx,
                   const std::string& lattice = "cubic") {
  return "dimension: " + std::to_string(dim) + "\ndomain: {lo: " + lo + ", hi: " + hi +
         "}\nresolution: {dx: " + std::to_string(dx) + ", lattice: " + lattice +
         "}\nmethod: {type: wcsph, c0: 10}\ntime: {end: 1}\n";
}

struct Scene {
  std::vector<std::array<double, 3>> fluid, wall;
  std::vector<SeedParticle> seeds;
};

Scene scene_of(const Case& c) {
  Scene s;
  generate_scene(c, [&](const SeedParticle& p) {
    (p.kind == Kind::Fluid ? s.fluid : s.wall).push_back(p.x);
    s.seeds.push_back(p);
  });
  return s;
}

/// Count times dx^D against the exact volume, within S sqrt(D) dx (see the top of the file).
void check_volume(const std::string& name, const std::string& yaml, double exact, double surface,
                  int dim, double dx) {
  const Case c = parse_case_text(yaml, name + ".yaml");
  ASSERT_EQ(c.fluid.size(), 1u);
  EXPECT_NEAR(c.fluid[0].volume, exact, 1e-9 * exact) << name << ": the case's volume";
  EXPECT_TRUE(c.fluid[0].volume_exact) << name;
  const Scene s = scene_of(c);
  const double measured = static_cast<double>(s.fluid.size()) * std::pow(dx, dim);
  const double bound = surface * std::sqrt(double(dim)) * dx;
  std::printf("%-22s N = %7zu  N dx^D = %.6g  exact %.6g  rel. error %+.2e  (bound %.2e)\n",
              name.c_str(), s.fluid.size(), measured, exact, (measured - exact) / exact,
              bound / exact);
  EXPECT_LE(std::abs(measured - exact), bound) << name;
  // The estimate before generation is the exact volume over dx^D.
  EXPECT_NEAR(estimate_particles(c), exact / std::pow(dx, dim), 1e-6 * exact / std::pow(dx, dim))
      << name;
}

TEST(ShapeVolume, Box2D) {  // not aligned with the lattice
  const double dx = 0.01;
  check_volume("box_2d",
               header(2, "[0, 0]", "[1, 1]", dx) +
                   "fluid: [{box: {lo: [0.123, 0.2071], hi: [0.7777, 0.61]}}]\n",
               (0.7777 - 0.123) * (0.61 - 0.2071), 2 * ((0.7777 - 0.123) + (0.61 - 0.2071)), 2, dx);
}

TEST(ShapeVolume, Circle) {
  const double dx = 0.01, r = 0.237;
  check_volume("circle",
               header(2, "[0, 0]", "[1, 1]", dx) +
                   "fluid: [{circle: {centre: [0.5013, 0.4871], radius: 0.237}}]\n",
               kPi * r * r, 2 * kPi * r, 2, dx);
}

TEST(ShapeVolume, CircleHexagonal) {
  const double dx = 0.01, r = 0.237;
  check_volume("circle_hexagonal",
               header(2, "[0, 0]", "[1, 1]", dx, "close_packed") +
                   "fluid: [{sphere: {centre: [0.5013, 0.4871], radius: 0.237}}]\n",
               kPi * r * r, 2 * kPi * r, 2, dx);
}

TEST(ShapeVolume, Sphere) {
  const double dx = 0.02, r = 0.3;
  check_volume("sphere",
               header(3, "[0, 0, 0]", "[1, 1, 1]", dx) +
                   "fluid: [{sphere: {centre: [0.51, 0.49, 0.503], radius: 0.3}}]\n",
               4.0 / 3.0 * kPi * r * r * r, 4 * kPi * r * r, 3, dx);
}

TEST(ShapeVolume, SphereFcc) {
  const double dx = 0.02, r = 0.3;
  check_volume("sphere_fcc",
               header(3, "[0, 0, 0]", "[1, 1, 1]", dx, "close_packed") +
                   "fluid: [{sphere: {centre: [0.51, 0.49, 0.503], radius: 0.3}}]\n",
               4.0 / 3.0 * kPi * r * r * r, 4 * kPi * r * r, 3, dx);
}

TEST(ShapeVolume, Cylinder) {
  const double dx = 0.02, r = 0.2, L = 0.61;
  check_volume("cylinder",
               header(3, "[0, 0, 0]", "[1, 1, 1]", dx) +
                   "fluid: [{cylinder: {axis: y, centre: [0.5, 0.5, 0.49], radius: 0.2, length: "
                   "0.61}}]\n",
               kPi * r * r * L, 2 * kPi * r * L + 2 * kPi * r * r, 3, dx);
}

TEST(ShapeVolume, HalfSpaceSlope) {
  // The tank [0, 1] x [0, 1] below the line through (0.5, 0.4) of slope 0.3: a trapezoid.
  const double dx = 0.01;
  const double left = 0.4 - 0.3 * 0.5, right = 0.4 + 0.3 * 0.5;
  check_volume("half_space_slope",
               header(2, "[0, 0]", "[1, 1]", dx) +
                   "fluid: [{half_space: {point: [0.5, 0.4], normal: [-0.3, 1]}}]\n",
               0.5 * (left + right), 1 + left + right + std::hypot(1.0, 0.3), 2, dx);
}

TEST(ShapeVolume, BoxCutByHalfSpace3D) {
  // [0.1, 0.9]^2 x [0.1, 0.7] below the plane z = 0.4 + 0.1 (x - 0.5) + 0.05 (y - 0.5).
  const double dx = 0.02;
  const double a = 0.8, h = 0.3;  // mean depth above z = 0.1: the plane's mean height - 0.1
  check_volume("box_and_half_space",
               header(3, "[0, 0, 0]", "[1, 1, 1]", dx) +
                   "fluid: [{box: {lo: [0.1, 0.1, 0.1], hi: [0.9, 0.9, 0.7]}, intersect: "
                   "[{half_space: {point: [0.5, 0.5, 0.4], normal: [-0.1, -0.05, 1]}}]}]\n",
               a * a * h, 2 * a * a + 4 * a * h + 0.1 * a * a, 3, dx);
}

TEST(ShapeVolume, Polygon) {
  // An L-shaped hexagon: the square [0.1, 0.8]^2 minus [0.5, 0.8] x [0.45, 0.8].
  const double dx = 0.01;
  check_volume("polygon",
               header(2, "[0, 0]", "[1, 1]", dx) +
                   "fluid: [{polygon: {points: [[0.1, 0.1], [0.8, 0.1], [0.8, 0.45], [0.5, "
                   "0.45], [0.5, 0.8], [0.1, 0.8]]}}]\n",
               0.7 * 0.7 - 0.3 * 0.35, 4 * 0.7, 2, dx);
}

TEST(ShapeVolume, PoolMinusDrop) {
  const double dx = 0.01, r = 0.15;
  check_volume("box_minus_circle",
               header(2, "[0, 0]", "[1, 1]", dx) +
                   "fluid: [{box: {lo: [0, 0], hi: [1, 0.6]}, minus: [{circle: {centre: [0.5, "
                   "0.3], radius: 0.15}}]}]\n",
               0.6 - kPi * r * r, 2 * 1.6 + 2 * kPi * r, 2, dx);
}

// --- one lattice per scene ---------------------------------------------------------------------

double nearest_pair(const std::vector<std::array<double, 3>>& x, int dim) {
  double best = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      double d2 = 0;
      for (int k = 0; k < dim; ++k) d2 += (x[i][k] - x[j][k]) * (x[i][k] - x[j][k]);
      best = std::min(best, d2);
    }
  return std::sqrt(best);
}

void check_seam(const std::string& lattice, int dim, double nearest_over_dx) {
  const double dx = 0.05;
  const std::string lo = dim == 2 ? "[0, 0]" : "[0, 0, 0]";
  const std::string hi = dim == 2 ? "[1.013, 0.77]" : "[0.613, 0.47, 0.39]";
  // Split at a place that is no multiple of any lattice spacing.
  const std::string cut = "0.4371";
  const std::string rest = dim == 2 ? ", 0.77]" : ", 0.47, 0.39]";
  const std::string zero = dim == 2 ? ", 0]" : ", 0, 0]";
  const std::string top = dim == 2 ? "[1.013, 0.77]" : "[0.613, 0.47, 0.39]";
  const std::string walls = "walls: {sides: [x-, x+, y-]}\n";
  const Case two = parse_case_text(
      header(dim, lo, hi, dx, lattice) + "fluid:\n  - box: {lo: " + lo + ", hi: [" + cut + rest +
          "}\n  - box: {lo: [" + cut + zero + ", hi: " + top + "}\n" + walls,
      "two.yaml");
  const Case one = parse_case_text(header(dim, lo, hi, dx, lattice) + "fluid: [{box: {lo: " + lo +
                                       ", hi: " + top + "}}]\n" + walls,
                                   "one.yaml");
  Scene a = scene_of(two), b = scene_of(one);
  ASSERT_FALSE(a.fluid.empty());
  EXPECT_EQ(a.fluid.size(), b.fluid.size()) << lattice << " " << dim << "D";
  auto sorted = [](std::vector<std::array<double, 3>> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted(a.fluid), sorted(b.fluid)) << "the two blocks' particles are the union's";
  std::vector<std::array<double, 3>> all = a.fluid;
  all.insert(all.end(), a.wall.begin(), a.wall.end());
  EXPECT_GE(nearest_pair(all, dim), nearest_over_dx * dx * (1 - 1e-9))
      << "a pair closer than the lattice's nearest distance (fluid and walls)";
  std::printf("seam %s %dD: %zu fluid particles either way, nearest pair %.6g dx\n",
              lattice.c_str(), dim, a.fluid.size(), nearest_pair(all, dim) / dx);
}

TEST(Lattice, SeamCubic2D) {
  check_seam("cubic", 2, 1.0);
}
TEST(Lattice, SeamHexagonal2D) {
  check_seam("close_packed", 2, std::sqrt(2.0 / std::sqrt(3.0)));
}
TEST(Lattice, SeamCubic3D) {
  check_seam("cubic", 3, 1.0);
}
TEST(Lattice, SeamFcc3D) {
  check_seam("close_packed", 3, std::pow(2.0, 1.0 / 6.0));
}

TEST(Lattice, DropAndPoolMinusDropAreOnePool) {
  // A pool with a drop-shaped hole plus the drop: exactly the pool's particles.
  const std::string head = header(2, "[0, 0]", "[1, 1]", 0.02, "close_packed");
  const Case split = parse_case_text(
      head +
          "fluid:\n  - box: {lo: [0, 0], hi: [1, 0.6]}\n    minus: [{circle: {centre: [0.5, "
          "0.3], radius: 0.15}}]\n  - circle: {centre: [0.5, 0.3], radius: 0.15}\n",
      "split.yaml");
  const Case pool =
      parse_case_text(head + "fluid: [{box: {lo: [0, 0], hi: [1, 0.6]}}]\n", "pool.yaml");
  Scene a = scene_of(split), b = scene_of(pool);
  std::sort(a.fluid.begin(), a.fluid.end());
  std::sort(b.fluid.begin(), b.fluid.end());
  EXPECT_EQ(a.fluid, b.fluid);
}

TEST(Lattice, ObstacleParticlesAreWallsKeepingTheInset) {
  const double dx = 0.02;
  const Case c = parse_case_text(
      header(2, "[0, 0]", "[1, 1]", dx) +
          "fluid: [{box: {lo: [0, 0], hi: [1, 0.5]}}]\nobstacles: [{circle: {centre: [0.5, "
          "0.2], radius: 0.1}}]\nwalls: {sides: [x-, x+, y-]}\n",
      "obstacle.yaml");
  const Scene s = scene_of(c);
  std::size_t inside_obstacle = 0;
  for (const auto& x : s.wall)
    if (std::hypot(x[0] - 0.5, x[1] - 0.2) < 0.1) ++inside_obstacle;
  // The obstacle's particles fill a ring wall_layers() dx deep (3 for the cubic kernel's default).
  EXPECT_GT(inside_obstacle, 0u);
  for (const auto& x : s.fluid)
    EXPECT_GE(std::hypot(x[0] - 0.5, x[1] - 0.2), 0.1 + 0.5 * dx - 1e-9)
        << "fluid closer than dx/2 to the obstacle's surface";
  EXPECT_GE(nearest_pair(s.fluid, 2), dx * (1 - 1e-9));
  const Resolved r = resolve(c);
  EXPECT_EQ(static_cast<std::size_t>(r.n_wall), s.wall.size());
}

// --- hydrostatic start -------------------------------------------------------------------------

const char* kTank =
    "dimension: 2\ndomain: {lo: [0, 0], hi: [0.1, 1.2]}\nresolution: {dx: 0.01}\n"
    "fluid: [{box: {lo: [0, 0], hi: [0.1, 1.0]}, initial: hydrostatic}]\n"
    "walls: {sides: [x-, x+, y-]}\nmethod: {type: wcsph}\ntime: {end: 1e-4, dt: 1e-5}\n"
    "output: {interval: 0, fields: [density, pressure]}\neffects: {gravity: [0, -9.81]}\n";

TEST(Hydrostatic, SeedsHoldTheRestPressureAndTaitDensity) {
  const Case c = parse_case_text(kTank, "tank.yaml");
  const Resolved r = resolve(c);
  const double rho0 = 1000, g = 9.81, H = 1.0, gamma = 7.0;
  const double B = rho0 * r.c0 * r.c0 / gamma;
  double bottom = 0.0;
  int n_bottom = 0;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind != Kind::Fluid) return;
    const double p = rho0 * g * (H - s.x[1]);  // the hydrostatic law, at the particle
    EXPECT_NEAR(s.pressure, p, 1e-9 * rho0 * g * H);
    EXPECT_NEAR(s.density, rho0 * std::pow(1 + p / B, 1 / gamma), 1e-9 * rho0);  // Tait inverted
    if (s.x[1] < 0.01) bottom += s.pressure, ++n_bottom;
  });
  ASSERT_GT(n_bottom, 0);
  EXPECT_NEAR(bottom / n_bottom / (rho0 * g * H), 1.0, 0.01);
}

/// Mean pressure at t = 0 of the bottom row (y < dx) of a WCSPH run of the tank.
double bottom_pressure_at_start(const std::string& yaml, const std::string& tag) {
  const Case c = parse_case_text(yaml, tag + ".yaml");
  const auto dir = testing::run_in_temp_dir(c, tag);
  EXPECT_FALSE(dir.empty());
  if (dir.empty()) return NAN;
  const SnapshotData s = read_snapshot(dir / "snapshot_00000.h5", "fluid");
  EXPECT_EQ(s.time, 0.0);
  const auto& x = s.field("position");
  const auto& p = s.field("pressure");
  double sum = 0.0;
  int n = 0;
  for (std::int64_t i = 0; i < s.count; ++i)
    if (x[3 * i + 1] < 0.01) sum += p[i], ++n;
  std::filesystem::remove_all(dir);
  return sum / n;
}

TEST(Hydrostatic, WcsphBottomPressureAtStartWithinOnePercent) {
  const double rho0_g_H = 1000 * 9.81 * 1.0;
  const double p = bottom_pressure_at_start(kTank, "hydrostatic");
  std::printf(
      "WCSPH, t = 0: bottom-row pressure %.2f Pa = %.4f rho0 g H (the row at y = dx/2: "
      "%.4f)\n",
      p, p / rho0_g_H, 1.0 - 0.005);
  EXPECT_NEAR(p / rho0_g_H, 1.0, 0.01);
  // Without the hydrostatic start the pool starts unloaded (issue 10: "pools start at zero
  // pressure").
  std::string uniform = kTank;
  uniform.replace(uniform.find(", initial: hydrostatic"), 22, "");
  const double p0 = bottom_pressure_at_start(uniform, "uniform");
  std::printf("WCSPH, t = 0, uniform start: bottom-row pressure %.2f Pa\n", p0);
  EXPECT_LT(p0, 0.5 * rho0_g_H);
}

TEST(Hydrostatic, HybridEosBottomPressureAtStartWithinOnePercent) {
  // The eos reading's pressure K (rho~ / rho0 - 1) on the displacement density: its seeds carry
  // the inverted equation of state's density (through their mass), so the first step's pressure
  // is hydrostatic.
  std::string eos = kTank;
  eos.replace(eos.find("method: {type: wcsph}"), 21, "method: {type: hybrid, reading: eos}");
  const Case c = parse_case_text(eos, "tank_eos.yaml");
  const Resolved r = resolve(c);
  const double rho0 = 1000, K = rho0 * r.c0 * r.c0;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind != Kind::Fluid) return;
    EXPECT_NEAR(s.density, rho0 * (1 + s.pressure / K), 1e-9 * rho0);  // the EOS inverted
  });
  const double rho0_g_H = 1000 * 9.81 * 1.0;
  const double p = bottom_pressure_at_start(eos, "hydrostatic_eos");
  std::printf("hybrid eos, t = 0: bottom-row pressure %.2f Pa = %.4f rho0 g H\n", p, p / rho0_g_H);
  EXPECT_NEAR(p / rho0_g_H, 1.0, 0.01);
}

TEST(Hydrostatic, TiltedSurfaceFollowsTheColumn) {
  // Below the line y = 0.5 + 0.2 (x - 0.5): p = rho0 g (surface(x) - y).
  const Case c = parse_case_text(
      header(2, "[0, 0]", "[1, 1]", 0.02) +
          "fluid: [{box: {lo: [0, 0], hi: [1, 0.8]}, intersect: [{half_space: {point: [0.5, "
          "0.5], normal: [-0.2, 1]}}], initial: hydrostatic}]\neffects: {gravity: [0, -9.81]}\n",
      "tilted.yaml");
  std::size_t n = 0;
  generate_scene(c, [&](const SeedParticle& s) {
    if (s.kind != Kind::Fluid) return;
    ++n;
    const double surface = 0.5 + 0.2 * (s.x[0] - 0.5);
    EXPECT_NEAR(s.pressure, 1000 * 9.81 * (surface - s.x[1]), 1e-6 * 1000 * 9.81);
  });
  EXPECT_GT(n, 0u);
}

// --- particles from a file ---------------------------------------------------------------------

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("hybridsph_shapes_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Import, CsvRoundTrip) {
  const auto file = temp_path("drop.csv");
  std::vector<std::array<double, 4>> rows{
      {0.1, 0.2, 0.5, -1.0}, {0.3, 0.25, 0.0, 0.0}, {0.7, 0.9, -0.25, 2.5}};
  {
    std::ofstream out(file);
    out << "# a few particles\nx, y, vx, vy\n";
    for (const auto& r : rows) out << r[0] << ", " << r[1] << ", " << r[2] << ", " << r[3] << "\n";
  }
  const Case c = parse_case_text(
      header(2, "[0, 0]", "[1, 1]", 0.05) + "fluid: [{file: {path: " + file.string() + "}}]\n",
      "import.yaml");
  std::vector<SeedParticle> got;
  generate_scene(c, [&](const SeedParticle& s) { got.push_back(s); });
  ASSERT_EQ(got.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(got[i].x[0], rows[i][0]);
    EXPECT_EQ(got[i].x[1], rows[i][1]);
    EXPECT_EQ(got[i].v[0], rows[i][2]);
    EXPECT_EQ(got[i].v[1], rows[i][3]);
  }
  std::filesystem::remove(file);
}

void write_dataset(hid_t file, const char* name, const std::vector<double>& data, hsize_t rows,
                   hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t set =
      H5Dcreate2(file, name, H5T_NATIVE_DOUBLE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Dclose(set);
  H5Pclose(lcpl);
  H5Sclose(space);
}

TEST(Import, Hdf5RoundTrip) {
  const auto file = temp_path("block.h5");
  const std::vector<double> x{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};  // 3 x 3
  const std::vector<double> v{1, 0, 0, 0, 2, 0, 0, 0, 3};
  {
    const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    write_dataset(f, "fluid/position", x, 3, 3);
    write_dataset(f, "fluid/velocity", v, 3, 3);
    H5Fclose(f);
  }
  const Case c = parse_case_text(header(3, "[0, 0, 0]", "[1, 1, 1]", 0.05) +
                                     "fluid: [{file: {path: " + file.string() +
                                     ", velocities: fluid/velocity}}]\n",
                                 "import.yaml");
  std::vector<SeedParticle> got;
  generate_scene(c, [&](const SeedParticle& s) { got.push_back(s); });
  ASSERT_EQ(got.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(got[i].x[k], x[3 * i + k]);
      EXPECT_EQ(got[i].v[k], v[3 * i + k]);
    }
  std::filesystem::remove(file);
}

TEST(Import, SnapshotReimportsAsTheScene) {
  const std::string yaml = header(2, "[0, 0]", "[1, 1]", 0.05) +
                           "fluid: [{circle: {centre: [0.5, 0.5], radius: 0.3}, velocity: [0.5, "
                           "-0.25]}]\noutput: {fields: [velocity]}\n";
  Case c = parse_case_text(yaml, "snap.yaml");
  c.time.max_steps = 1;
  const auto dir = testing::run_in_temp_dir(c, "snapshot_import");
  ASSERT_FALSE(dir.empty());
  const Case back = parse_case_text(header(2, "[0, 0]", "[1, 1]", 0.05) + "fluid: [{file: {path: " +
                                        (dir / "snapshot_00000.h5").string() +
                                        ", velocities: fluid/velocity}}]\n",
                                    "back.yaml");
  const Scene a = scene_of(c), b = scene_of(back);
  ASSERT_EQ(a.seeds.size(), b.seeds.size());
  for (std::size_t i = 0; i < a.seeds.size(); ++i) {  // the snapshot is in id order
    EXPECT_EQ(a.seeds[i].x, b.seeds[i].x);
    EXPECT_EQ(a.seeds[i].v, b.seeds[i].v);
  }
  std::filesystem::remove_all(dir);
}

// --- error messages ----------------------------------------------------------------------------

void expect_error(const std::string& yaml, const std::string& key, const std::string& part) {
  try {
    parse_case_text(yaml, "bad.yaml");
    ADD_FAILURE() << "no error for " << key;
  } catch (const CaseError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    EXPECT_GT(e.line(), 0) << e.what();
  }
}

TEST(ShapeErrors, Messages) {
  const std::string h2 = header(2, "[0, 0]", "[1, 1]", 0.05);
  const std::string h3 = header(3, "[0, 0, 0]", "[1, 1, 1]", 0.05);
  expect_error(h2 + "fluid: [{circle: {centre: [0.5, 0.5], radius: -1}}]\n",
               "fluid[0].circle.radius", "expected a number > 0");
  expect_error(h2 + "fluid: [{circle: {center: [0.5, 0.5], radius: 0.1}}]\n",
               "fluid[0].circle.center", "did you mean 'centre'?");
  expect_error(h2 + "fluid: [{circle: {centre: [0.5], radius: 0.1}}]\n", "fluid[0].circle.centre",
               "expected a list of 2 numbers");
  expect_error(h3 + "fluid: [{circle: {centre: [0.5, 0.5, 0.5], radius: 0.1}}]\n",
               "fluid[0].circle", "a circle is a 2D shape");
  expect_error(h2 + "fluid: [{cylinder: {axis: z, centre: [0.5, 0.5], radius: 0.1, length: 1}}]\n",
               "fluid[0].cylinder", "a cylinder is a 3D shape");
  expect_error(h3 + "fluid: [{cylinder: {axis: w, centre: [0.5, 0.5, 0.5], radius: 0.1, length: "
                    "0.5}}]\n",
               "fluid[0].cylinder.axis", "expected one of x, y, z");
  expect_error(h2 + "fluid: [{half_space: {point: [0.5, 0.5], normal: [0, 0]}}]\n",
               "fluid[0].half_space.normal", "the zero vector");
  expect_error(h2 + "fluid: [{polygon: {points: [[0.1, 0.1], [0.9, 0.9], [0.9, 0.1], [0.1, "
                    "0.9]]}}]\n",
               "fluid[0].polygon.points", "cross");
  expect_error(h2 + "fluid: [{polygon: {points: [[0.1, 0.1], [0.9, 0.9]]}}]\n",
               "fluid[0].polygon.points", "a polygon of 2 vertices");
  expect_error(h2 + "fluid: [{box: {lo: [0, 0], hi: [1, 1]}, sphere: {centre: [0.5, 0.5], radius: "
                    "0.1}}]\n",
               "fluid[0].sphere", "a second shape (box given on line");
  expect_error(h2 + "fluid: [{circle: {centre: [0.5, 0.5], radius: 0.6}}]\n", "fluid[0].circle",
               "outside the domain");
  expect_error(h2 + "fluid: [{circle: {centre: [0.5, 0.5], radius: 0.001}}]\n", "fluid[0].circle",
               "holds no particle");
  expect_error(h2 + "fluid:\n  - box: {lo: [0, 0], hi: [1, 0.5]}\n  - circle: {centre: [0.5, 0.5], "
                    "radius: 0.2}\n",
               "fluid[1].circle", "overlaps fluid[0]");
  expect_error(h2 + "fluid: [{box: {lo: [0, 0], hi: [1, 1]}, minus: [{sphere: {centre: [0.5, 0.5], "
                    "radius: 0.1}, radius: 2}]}]\n",
               "fluid[0].minus[0].radius", "unknown key 'radius'");
  expect_error(h2 + "fluid: [{file: {path: /nonexistent/drop.csv}}]\n", "fluid[0].file.path",
               "no such file");
  expect_error(h2 + "fluid: [{file: {path: drop.xyz}}]\n", "fluid[0].file.path",
               "cannot tell the format");
  expect_error(h2 + "fluid: [{box: {lo: [0, 0], hi: [1, 1]}, initial: hydrostatic}]\n",
               "fluid[0].initial", "without gravity");
  expect_error(h2 + "fluid: [{box: {lo: [0, 0], hi: [1, 1]}, initial: hydrostatik}]\n",
               "fluid[0].initial", "did you mean 'hydrostatic'?");
  expect_error(h2 + "fluid: [{box: {lo: [0, 0], hi: [1, 1]}}]\nobstacles: [{circle: {centre: [3, "
                    "3], radius: 0.5}}]\n",
               "obstacles[0].circle", "lies outside the domain");
  expect_error(h2 + "fluid: [{box: {lo: [0, 0], hi: [1, 1]}}]\nobstacles: [{velocity: [1, 0]}]\n",
               "obstacles[0].velocity", "unknown key 'velocity'");
  const auto csv = temp_path("bad.csv");
  {
    std::ofstream out(csv);
    out << "x, y\n0.1, 0.2\n0.3, oops\n";
  }
  expect_error(h2 + "fluid: [{file: {path: " + csv.string() + "}}]\n", "fluid[0].file.path",
               ":3: '0.3, oops' is not a row of numbers");
  std::filesystem::remove(csv);
}

}  // namespace
}  // namespace hybridsph
