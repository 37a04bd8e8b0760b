// The validated description of one run, as read from a case file (YAML).
//
// Data flow: case.yaml -> parse_case() -> Case -> Scene -> ... Everything downstream reads a
// Case and never the YAML tree, so every check on user input lives in src/case.cpp.
#pragma once

#include "hybridsph/kernel.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hybridsph {

using Real3 = std::array<double, 3>;  ///< Case-level vectors: always 3 components, zero-padded.

/// Bad user input. `key` is the dotted path of the offending entry ("time.dt", "fluid[1].box"),
/// `line` its 1-based line in the case file (0 when it came from --set or has no line), and
/// `what()` the full one-line message printed to the user.
class CaseError : public std::runtime_error {
 public:
  CaseError(std::string key, int line, const std::string& message)
      : std::runtime_error(message), key_(std::move(key)), line_(line) {}
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  std::string key_;
  int line_;
};

/// How fluid blocks are filled: a square/cubic lattice of spacing dx, or the close-packed one
/// (hexagonal in 2D, FCC in 3D) of the same number density, one particle per dx^D.
enum class LatticeKind { Cubic, ClosePacked };

struct Box {
  Real3 lo{0, 0, 0};
  Real3 hi{0, 0, 0};
};

namespace geometry {
class Shape;  // src/geometry/shapes.hpp
}

/// Particles read from a file (a fluid block's `file:`), positions and optional velocities.
struct ImportedParticles {
  std::vector<Real3> x, v;
  bool has_velocity = false;
};

/// How a fluid block starts: at its block pressure (`uniform`), or at rest under gravity
/// (`hydrostatic`: p = density g (surface - height), and for a method with an equation of
/// state the density that gives that pressure).
enum class InitialState { Uniform, Hydrostatic };

/// A region filled with fluid particles on the scene's lattice of spacing `dx` (the case's
/// resolution.dx unless the block sets its own), or a set of particles read from a file.
struct FluidBlock {
  /// The box for a box block; the bounding box (clipped by the domain) of any other shape.
  Box box;
  /// The shape (box, sphere, ..., with its minus/intersect parts); null: the box itself.
  std::shared_ptr<const geometry::Shape> shape;
  /// Imported particles (`file:`), placed as read; null for a shape.
  std::shared_ptr<const ImportedParticles> particles;
  /// Volume of the shape inside the domain (exact when `volume_exact`; else a quadrature);
  /// imported particles: their count times dx^D.
  double volume = 0.0;
  bool volume_exact = true;
  InitialState initial = InitialState::Uniform;
  Real3 velocity{0, 0, 0};
  std::optional<double> dx;        ///< spacing override (Sod's 8:1 setup)
  std::optional<double> density;   ///< default: material.rho0
  std::optional<double> pressure;  ///< initial pressure (gas: sets internal energy)
  std::optional<double> mass;      ///< per-particle mass override (Sod as printed in the paper)
};

/// Boundary particles on the named sides of the domain box, `layers` deep, outside the box.
struct Walls {
  /// sides[2*axis + 0] is the low side of that axis, sides[2*axis + 1] the high side.
  std::array<bool, 6> sides{false, false, false, false, false, false};
  /// Lattice layers; 0 (the default): as few as give a particle at the wall a full support,
  /// see wall_layers() in scene.hpp.
  int layers = 0;
  /// Set when the case has obstacles: their boundary particles are walls' particles too.
  bool obstacles = false;
  /// Monaghan (1994)'s short-range wall force (methods/shared/boundary.hpp): range r0 in units
  /// of dx and strength D in units of v_ref^2; strength 0 turns it off (docs/method.md, "Walls").
  double repulsion_range = 0.0;      ///< 0: the default (kWallRepulsionRange)
  double repulsion_strength = -1.0;  ///< < 0: the default (kWallRepulsionStrength)
  /// Whether the scene has boundary particles (on a side or in an obstacle).
  bool any() const {
    if (obstacles) return true;
    for (bool s : sides)
      if (s) return true;
    return false;
  }
};

/// An obstacle inside the domain: boundary particles on the scene's lattice filling the shape
/// to the walls' depth (wall_layers() spacings), of the same kind as the walls' particles.
struct Obstacle {
  std::shared_ptr<const geometry::Shape> shape;
  Box box;              ///< bounding box clipped by the domain
  double volume = 0.0;  ///< of the shape inside the domain
};

struct Material {
  double rho0 = 1000.0;
  double viscosity = 0.0;  ///< kinematic viscosity nu [m^2/s]
};

class MethodRoom;
struct MethodParams;

/// The method a case names: its room (src/methods/<type>/, found in the registry) and the
/// parameters the room read from the case's method map.
struct Method {
  std::string type;
  const MethodRoom* room = nullptr;
  std::shared_ptr<const MethodParams> params;
  /// The room's parameter struct (e.g. c.method.get<HybridParams>()); throws std::bad_cast for
  /// another method's.
  template <class P>
  const P& get() const {
    return dynamic_cast<const P&>(*params);
  }
};

struct Kernel {
  KernelKind kind = KernelKind::Cubic;
  double support = 2.0;  ///< support radius as a multiple of dx (the paper's h)
};

struct Time {
  double end = 1.0;
  std::optional<double> dt;  ///< fixed step; unset: CFL
  double cfl = 0.25;
  std::int64_t max_steps = 0;  ///< 0: unlimited
};

struct Output {
  double interval = 0.0;             ///< simulated time between snapshots; 0: only first and last
  double checkpoint_interval = 0.0;  ///< simulated time between checkpoints; 0: none
  std::vector<std::string> fields{"velocity", "density", "pressure"};
};

/// How the cells are shared among the ranks (hybridsph/decomposition.hpp). Results never depend
/// on it, only the balance of work and the halo volume do.
struct DecompositionSpec {
  enum class Type { Slabs, Metis } type = Type::Slabs;
  /// Re-partition when the most loaded rank holds more than this times the mean particle count
  /// (checked every 100 steps).
  double imbalance = 1.05;
};

/// Effects a scene may name. Each one that is unset is never constructed.
struct Effects {
  std::optional<Real3> gravity;  ///< acceleration vector
  struct Viscosity {
    enum class Model { Artificial, Laminar, Damped } model = Model::Artificial;
    double alpha = 0.05;  ///< artificial viscosity coefficient (model: artificial)
  };
  std::optional<Viscosity> viscosity;
};

struct Case {
  std::string name;
  std::string source;  ///< path of the case file
  int dimension = 2;
  Box domain;
  std::array<bool, 3> periodic{false, false, false};
  double dx = 0.0;  ///< particle spacing (one particle per dx^D)
  /// Fluid lattice; unset: close-packed for the hybrid method (the potential's stable packing,
  /// docs/method.md), cubic otherwise.
  std::optional<LatticeKind> lattice;
  std::vector<FluidBlock> fluid;
  Walls walls;
  std::vector<Obstacle> obstacles;
  Material material;
  Method method;
  Kernel kernel;
  Time time;
  Output output;
  Effects effects;
  DecompositionSpec decomposition;
  /// Fluid that leaves the domain through an open side (no wall, not periodic) or over a
  /// wall's top (case key `escape`): removed from the run and reported (the default), or the
  /// run stops there (exit status 3, summary.json status "escaped").
  enum class Escape { Remove, Stop } escape = Escape::Remove;
  /// Where each key path was given: "FILE:LINE" or "--set KEY", and the line (0 for --set).
  std::map<std::string, std::pair<std::string, int>> source_locations;

  /// A CaseError for a problem found after parsing (e.g. when the phases are built), located
  /// at `key` or, when the case left it at its default, at the nearest enclosing entry.
  CaseError error(const std::string& key, const std::string& problem,
                  const std::string& expected) const;
  /// A warning line for a problem found after parsing, located like error().
  std::string warning(const std::string& key, const std::string& problem,
                      const std::string& advice) const;
  /// Where `key` (or its nearest enclosing entry) was given: "FILE:LINE" or "--set KEY", line.
  std::pair<std::string, int> location(const std::string& key) const;
  /// One line per accepted but questionable setting (e.g. a hybrid parameter outside the paper's
  /// stable range), formatted like an error ("warning: FILE:LINE: KEY: ..."); the CLI prints them.
  std::vector<std::string> warnings;
};

/// Reads and checks a case file. `overrides` are "key.path=value" strings from --set, applied
/// to the YAML tree before any check. Throws CaseError on any bad input.
Case parse_case(const std::string& path, const std::vector<std::string>& overrides = {});

/// Same, from YAML text (tests); `source` names it in messages.
Case parse_case_text(const std::string& yaml, const std::string& source,
                     const std::vector<std::string>& overrides = {});

}  // namespace hybridsph
