// hybridsph CASE.yaml [--output DIR] [--set key.path=value ...] [--validate] [--version] [--help]
#include "hybridsph/case.hpp"
#include "hybridsph/scene.hpp"
#include "hybridsph/simulation.hpp"

#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

constexpr const char* kUsage =
    "usage: hybridsph CASE.yaml [--output DIR] [--set key.path=value ...] [--validate]\n"
    "                 [--version] [--help]\n"
    "\n"
    "Runs an SPH simulation described by a case file (see docs/case-file.md).\n"
    "  --output DIR        where snapshots, series.xmf and summary.json go (default out/NAME)\n"
    "  --set key=value     overrides one case entry, e.g. --set time.end=0.5 --set "
    "method.type=hybrid\n"
    "  --validate          checks the case and prints what it resolves to, without running\n"
    "  --quiet             no progress lines\n"
    "  --skin FRACTION     Verlet skin of the neighbour lists, in units of the support radius\n"
    "                      (default 0.2; 0 rebuilds them every step)\n"
    "  --version           prints the version\n"
    "  --help              prints this text\n"
    "Exit status: 0 success, 1 run-time failure, 2 bad command line or case file.\n";

struct Args {
  std::string case_file, output;
  std::vector<std::string> overrides;
  double skin = -1.0;  ///< < 0: the default
  bool validate = false, version = false, help = false, quiet = false;
};

/// Throws std::invalid_argument with a message for the user.
Args parse_args(int argc, char** argv) {
  Args a;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    auto value = [&](const char* flag) {
      if (k + 1 >= argc) throw std::invalid_argument(std::string(flag) + " needs a value");
      return std::string(argv[++k]);
    };
    if (arg == "--output" || arg == "-o") {
      a.output = value("--output");
    } else if (arg.rfind("--output=", 0) == 0) {
      a.output = arg.substr(9);
    } else if (arg == "--set") {
      a.overrides.push_back(value("--set"));
    } else if (arg.rfind("--set=", 0) == 0) {
      a.overrides.push_back(arg.substr(6));
    } else if (arg == "--validate") {
      a.validate = true;
    } else if (arg == "--skin") {
      const std::string v = value("--skin");
      std::size_t used = 0;
      try {
        a.skin = std::stod(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || !(a.skin >= 0.0 && a.skin <= 1.0))
        throw std::invalid_argument("--skin needs a number in [0, 1], got '" + v + "'");
    } else if (arg == "--quiet") {
      a.quiet = true;
    } else if (arg == "--version") {
      a.version = true;
    } else if (arg == "--help" || arg == "-h") {
      a.help = true;
    } else if (!arg.empty() && arg[0] == '-') {
      throw std::invalid_argument("unknown option '" + arg + "'");
    } else if (a.case_file.empty()) {
      a.case_file = arg;
    } else {
      throw std::invalid_argument("more than one case file ('" + a.case_file + "', '" + arg + "')");
    }
  }
  for (const auto& o : a.overrides)
    if (o.find('=') == std::string::npos)
      throw std::invalid_argument("--set '" + o + "': expected key.path=value");
  if (!a.help && !a.version && a.case_file.empty())
    throw std::invalid_argument("no case file given");
  return a;
}

void print_resolved(const hybridsph::Case& c) {
  const auto r = hybridsph::resolve(c);
  std::printf("case %s (%s): valid\n", c.name.c_str(), c.source.c_str());
  std::printf("  dimension %d, method %s, kernel %s with support %.4g m (%.3g dx)\n", c.dimension,
              c.method.type.c_str(), hybridsph::to_string(c.kernel.kind), r.support,
              c.kernel.support);
  std::printf("  particles: %lld fluid (%.6g kg), %lld wall\n", static_cast<long long>(r.n_fluid),
              r.fluid_mass, static_cast<long long>(r.n_wall));
  std::printf("  expected neighbours (interior, rest lattice): %.0f\n", r.expected_neighbours);
  std::printf("  reference speed %.4g m/s, speed of sound %.4g m/s\n", r.v_ref, r.c0);
  if (r.cfl)
    std::printf("  dt: CFL %.3g, %.4g s at rest, about %.0f steps to t = %.4g s\n", c.time.cfl,
                r.dt, r.dt > 0 ? c.time.end / r.dt : 0.0, c.time.end);
  else
    std::printf("  dt: fixed %.4g s, %.0f steps to t = %.4g s\n", r.dt, c.time.end / r.dt,
                c.time.end);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  int status = 0;
  try {
    const Args args = parse_args(argc, argv);
    if (args.help || args.version) {
      if (rank == 0) std::printf("%s", args.help ? kUsage : "hybridsph " HYBRIDSPH_VERSION "\n");
    } else {
      // Every rank reads and checks the case: they reach the same verdict, and rank 0 alone
      // speaks. Nothing is written before the case is known to be good.
      const hybridsph::Case c = hybridsph::parse_case(args.case_file, args.overrides);
      if (rank == 0)
        for (const auto& w : c.warnings) std::fprintf(stderr, "%s\n", w.c_str());
      if (args.validate) {
        if (rank == 0) print_resolved(c);
      } else {
        hybridsph::RunOptions options;
        options.output_dir = args.output.empty() ? "out/" + c.name : args.output;
        options.progress = !args.quiet;
        if (args.skin >= 0.0) options.skin = args.skin;
        status = hybridsph::run_case(MPI_COMM_WORLD, c, options);
      }
    }
  } catch (const hybridsph::CaseError& e) {
    if (rank == 0) std::fprintf(stderr, "%s\n", e.what());
    status = 2;
  } catch (const std::invalid_argument& e) {
    // Command-line errors and set-up errors that every rank detects alike.
    if (rank == 0) std::fprintf(stderr, "error: %s\n%s", e.what(), kUsage);
    status = 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error on rank %d: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return status;
}
