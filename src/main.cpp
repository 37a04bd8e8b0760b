// hybridsph CASE.yaml [options]; hybridsph --restart DIR/checkpoint_NNNNN.h5 [options] (kUsage)
#include "hybridsph/case.hpp"
#include "hybridsph/io/snapshot.hpp"
#include "hybridsph/scene.hpp"
#include "hybridsph/simulation.hpp"

#include <fmt/format.h>
#include <mpi.h>

#include "hybridsph_commit.hpp"  // HYBRIDSPH_COMMIT, written at build time (CMakeLists.txt)

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

// Every option CLI11 registers in parse_args() is in the synopsis and described below it
// (tests/cli/check_command_line.py compares them).
constexpr const char* kUsage =
    "usage: hybridsph CASE.yaml [--output DIR] [--set key.path=value ...] [--validate]\n"
    "                 [--overwrite] [--quiet] [--max-memory GB] [--skin FRACTION]\n"
    "                 [--list-reuse relative|verlet] [--checkpoint-every-wall SECONDS]\n"
    "       hybridsph --restart DIR/checkpoint_NNNNN.h5 [--quiet] [--max-memory GB]\n"
    "                 [--checkpoint-every-wall SECONDS]\n"
    "       hybridsph --version | --help\n"
    "\n"
    "Runs an SPH simulation described by a case file (see docs/case-file.md).\n"
    "  -o, --output DIR    where snapshots, series.xmf and summary.json go (default out/NAME)\n"
    "  --set key=value     overrides one case entry, e.g. --set time.end=0.5 --set "
    "method.type=hybrid\n"
    "  --validate          checks the case and prints what it resolves to, without running\n"
    "  --overwrite         replaces an earlier run's output in DIR (refused without it)\n"
    "  --max-memory GB     refuses a scene estimated above GB per rank (default: the node's\n"
    "                      memory shared by its ranks); given, a rank whose peak resident set\n"
    "                      passes it stops the run after a checkpoint (exit status 5)\n"
    "  --checkpoint-every-wall SECONDS\n"
    "                      writes DIR/checkpoint_NNNNN.h5 every SECONDS of wall time (the\n"
    "                      case's output.checkpoint_interval: every so much simulated time;\n"
    "                      SIGTERM or SIGUSR1: one at the end of the step, then exit 4)\n"
    "  --restart FILE      continues the run of a checkpoint, on any number of ranks, in its\n"
    "                      folder (the case, the skin and the list reuse are the checkpoint's:\n"
    "                      no case file, --set, --output, --skin or --list-reuse); the result\n"
    "                      is bitwise the uninterrupted run's\n"
    "  --quiet             prints nothing on stdout: no header, progress lines or end-of-run\n"
    "                      table (summary.json holds the figures; warnings and errors still go\n"
    "                      to stderr)\n"
    "  --skin FRACTION     Verlet skin of the neighbour lists, in units of the support radius\n"
    "                      (default 0.2; 0 rebuilds them every step)\n"
    "  --list-reuse relative|verlet\n"
    "                      when the lists are kept: while neighbouring cells' particles have\n"
    "                      moved apart by at most the skin (relative, the default), or only\n"
    "                      while no particle has moved more than half of it (verlet)\n"
    "  --version           prints the version, the commit it was built from and the build's\n"
    "                      flavour (native or portable code, build type, pair cache)\n"
    "  -h, --help          prints this text\n"
    "Exit status: 0 success, 1 run-time failure, 2 bad command line, case file or output\n"
    "folder, 3 the watchdog stopped the run (it diverged, or fluid left the domain under\n"
    "escape: stop; summary.json says why), 4 stopped\n"
    "by SIGTERM or SIGUSR1 after writing a checkpoint (hybridsph --restart continues it), 5\n"
    "stopped over --max-memory after writing a checkpoint.\n"
    "Under mpirun, which exits 1 on SIGTERM whatever the ranks return, DIR/summary.json's\n"
    "\"status\": \"interrupted\" says that the run stopped at a checkpoint.\n";

constexpr const char* kVersion =
    "hybridsph " HYBRIDSPH_VERSION ", commit " HYBRIDSPH_COMMIT ", build " HYBRIDSPH_FLAVOUR "\n";

struct Args {
  std::string case_file, output, restart;
  std::vector<std::string> overrides;
  bool validate = false, version = false, help = false, quiet = false, overwrite = false;
  double max_memory_gb = 0.0;          ///< 0: the default bound
  double skin = -1.0;                  ///< < 0: the default
  std::string list_reuse;              ///< empty: the default
  double checkpoint_every_wall = 0.0;  ///< seconds; 0: none
};

// CLI11 reads "-ofoo" as "-o foo" and "--set=" as a --set without its value, where this
// program reads an unknown option '-ofoo' and an empty value. Such words reach CLI11 marked, as
// plain words it does not interpret, and are unmarked afterwards.
constexpr char kMark = '\x1f';

/// The options that take a value.
const std::vector<std::string> kValueOptions{"--output",    "--set",     "--max-memory",
                                             "--skin",      "--restart", "--checkpoint-every-wall",
                                             "--list-reuse"};

std::vector<std::string> marked_words(int argc, char** argv) {
  std::vector<std::string> words;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (!arg.empty() && arg.back() == '=' &&
        std::find(kValueOptions.begin(), kValueOptions.end(), arg.substr(0, arg.size() - 1)) !=
            kValueOptions.end()) {
      words.push_back(arg.substr(0, arg.size() - 1));
      words.push_back(std::string(1, kMark));
    } else if (arg.size() > 2 && arg[0] == '-' && arg[1] != '-') {
      words.push_back(kMark + arg);
    } else {
      words.push_back(arg);
    }
  }
  return words;
}

std::string unmarked(std::string word) {
  if (!word.empty() && word[0] == kMark) word.erase(0, 1);
  return word;
}

/// The first problem of the words CLI11 did not take (in command-line order): an unknown
/// option or a second case file; the case file is set on the way. Empty when there is none.
std::string sort_extras(const std::vector<std::string>& extras, Args& a) {
  for (const auto& word : extras) {
    const std::string arg = unmarked(word);
    if (!arg.empty() && arg[0] == '-') return fmt::format("unknown option '{}'", arg);
    if (!a.case_file.empty())
      return fmt::format("more than one case file ('{}', '{}')", a.case_file, arg);
    a.case_file = arg;
  }
  return {};
}

/// What a CLI11 parse error means in this program's words.
std::string explain(const CLI::ParseError& e, int argc, char** argv) {
  const std::string what = e.what();
  for (const auto& option : kValueOptions)
    if (what.rfind(option + ":", 0) == 0) return fmt::format("{} needs a value", option);
  // "NAME was given a disallowed flag override": --NAME=VALUE for a flag that takes none.
  const std::string name = what.substr(0, what.find(' '));
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]).rfind("--" + name + "=", 0) == 0)
      return fmt::format("unknown option '{}'", argv[k]);
  return what;
}

/// Throws std::invalid_argument with a message for the user. The options are CLI11's; the
/// words it does not take are the case file or mistakes, reported in command-line order.
Args parse_args(int argc, char** argv) {
  Args a;
  CLI::App app;
  app.set_help_flag();  // --help prints kUsage, below
  app.allow_extras();
  app.add_option("-o,--output", a.output)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--set", a.overrides)->allow_extra_args(false);  // one value per --set
  app.add_flag("--validate", a.validate)->disable_flag_override();
  app.add_flag("--overwrite", a.overwrite)->disable_flag_override();
  std::string max_memory, skin;
  app.add_option("--skin", skin)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--list-reuse", a.list_reuse)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--max-memory", max_memory)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::string every_wall;
  app.add_option("--checkpoint-every-wall", every_wall)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--restart", a.restart)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_flag("--quiet", a.quiet)->disable_flag_override();
  app.add_flag("--version", a.version)->disable_flag_override();
  app.add_flag("-h,--help", a.help)->disable_flag_override();
  std::vector<std::string> words = marked_words(argc, argv);
  std::reverse(words.begin(), words.end());  // CLI11 takes them last first
  try {
    app.parse(words);
  } catch (const CLI::ParseError& e) {
    // The words before the failing one come first, as they come first on the command line.
    const std::string earlier = sort_extras(app.remaining(), a);
    throw std::invalid_argument(earlier.empty() ? explain(e, argc, argv) : earlier);
  }
  if (const std::string error = sort_extras(app.remaining(), a); !error.empty())
    throw std::invalid_argument(error);
  max_memory = unmarked(max_memory);
  skin = unmarked(skin);
  every_wall = unmarked(every_wall);
  if (app.count("--max-memory") > 0) {
    char* end = nullptr;
    a.max_memory_gb = std::strtod(max_memory.c_str(), &end);
    if (end == max_memory.c_str() || *end != 0 || !(a.max_memory_gb > 0) || a.max_memory_gb > 1e9)
      throw std::invalid_argument(
          fmt::format("--max-memory '{}': expected a number of GB > 0", max_memory));
  }
  if (app.count("--skin") > 0) {
    char* end = nullptr;
    a.skin = std::strtod(skin.c_str(), &end);
    if (end == skin.c_str() || *end != 0 || !(a.skin >= 0.0 && a.skin <= 1.0))
      throw std::invalid_argument(fmt::format("--skin needs a number in [0, 1], got '{}'", skin));
  }
  a.list_reuse = unmarked(a.list_reuse);
  if (app.count("--list-reuse") > 0 && a.list_reuse != "relative" && a.list_reuse != "verlet")
    throw std::invalid_argument(
        fmt::format("--list-reuse needs 'relative' or 'verlet', got '{}'", a.list_reuse));
  if (!every_wall.empty()) {
    char* end = nullptr;
    a.checkpoint_every_wall = std::strtod(every_wall.c_str(), &end);
    if (end == every_wall.c_str() || *end != 0 || !(a.checkpoint_every_wall > 0) ||
        a.checkpoint_every_wall > 1e9)
      throw std::invalid_argument(fmt::format(
          "--checkpoint-every-wall '{}': expected a number of seconds > 0", every_wall));
  }
  a.output = unmarked(a.output);
  if (app.count("--output") > 0 && a.output.empty())
    throw std::invalid_argument("--output needs a folder, got ''");
  a.restart = unmarked(a.restart);
  for (auto& o : a.overrides) o = unmarked(o);
  for (const auto& o : a.overrides)
    if (o.find('=') == std::string::npos)
      throw std::invalid_argument(fmt::format("--set '{}': expected key.path=value", o));
  if (!a.restart.empty()) {
    if (!a.case_file.empty())
      throw std::invalid_argument("--restart takes the case from the checkpoint: no case file");
    if (!a.overrides.empty() || !a.output.empty() || a.overwrite)
      throw std::invalid_argument(
          "--restart continues the checkpoint's case in its folder: no --set, --output or "
          "--overwrite");
    if (a.skin >= 0.0 || !a.list_reuse.empty())
      throw std::invalid_argument(
          "--restart keeps the checkpoint's neighbour lists: no --skin or --list-reuse");
  }
  if (!a.help && !a.version && a.case_file.empty() && a.restart.empty())
    throw std::invalid_argument("no case file given");
  return a;
}

/// A bad command line (parse_args()): said with the usage text.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

void print_resolved(const hybridsph::Case& c, int ranks, double memory_bound) {
  const auto r = hybridsph::resolve(c);
  for (const auto& w : hybridsph::resolved_warnings(c, r)) fmt::print(stderr, "{}\n", w);
  fmt::print("case {} ({}): valid\n", c.name, c.source);
  fmt::print("  dimension {}, method {}, kernel {} with support {:.4g} m ({:.3g} dx)\n",
             c.dimension, c.method.type, hybridsph::to_string(c.kernel.kind), r.support,
             c.kernel.support);
  fmt::print("  particles: {} fluid ({:.6g} kg), {} wall\n", r.n_fluid, r.fluid_mass, r.n_wall);
  for (const auto& cut : r.obstacle_cuts) fmt::print("  {}\n", hybridsph::describe(cut));
  fmt::print("  expected neighbours (interior, rest lattice): {:.0f}\n", r.expected_neighbours);
  fmt::print("  reference speed {:.4g} m/s, speed of sound {:.4g} m/s\n", r.v_ref, r.c0);
  if (r.cfl)
    fmt::print("  dt: CFL {:.3g}, {:.4g} s at rest, about {:.0f} steps to t = {:.4g} s\n",
               c.time.cfl, r.dt, r.dt > 0 ? c.time.end / r.dt : 0.0, c.time.end);
  else
    fmt::print("  dt: fixed {:.4g} s, {:.0f} steps to t = {:.4g} s\n", r.dt, c.time.end / r.dt,
               c.time.end);
  const auto memory = hybridsph::estimate_memory(c, ranks);
  fmt::print("  memory: about {:.3g} MB per rank on {} rank{} (bound {:.3g} GB per rank)\n",
             memory.per_rank / 1e6, ranks, ranks > 1 ? "s" : "", memory_bound / 1e9);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  int status = 0;
  try {
    const Args args = [&] {
      try {
        return parse_args(argc, argv);
      } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
      }
    }();
    if (args.help || args.version) {
      if (rank == 0) fmt::print("{}", args.help ? kUsage : kVersion);
    } else {
      // Every rank reads and checks the case: they reach the same verdict, and rank 0 alone
      // speaks. Nothing is written before the case is known to be good.
      std::vector<std::string> overrides = args.overrides;
      const hybridsph::Case c = args.restart.empty()
                                    ? hybridsph::parse_case(args.case_file, args.overrides)
                                    : hybridsph::restart_case(args.restart, &overrides);
      if (rank == 0)
        for (const auto& w : c.warnings) fmt::print(stderr, "{}\n", w);
      if (args.validate) {
        int ranks = 1;
        MPI_Comm_size(MPI_COMM_WORLD, &ranks);
        hybridsph::RunOptions limits;
        limits.max_memory_per_rank = args.max_memory_gb * 1e9;
        const double bound = hybridsph::memory_bound_per_rank(MPI_COMM_WORLD, limits);
        hybridsph::check_memory(c, ranks, bound);
        if (rank == 0) print_resolved(c, ranks, bound);
      } else {
        hybridsph::RunOptions options;
        options.output_dir = args.output.empty() ? "out/" + c.name : args.output;
        options.case_overrides = overrides;
        options.checkpoint_every_wall = args.checkpoint_every_wall;
        if (!args.restart.empty()) {  // it continues in the checkpoint's folder
          options.restart = args.restart;
          options.output_dir = options.restart.parent_path();
          if (options.output_dir.empty()) options.output_dir = ".";
        }
        options.progress = !args.quiet;
        options.overwrite = args.overwrite;
        options.max_memory_per_rank = args.max_memory_gb * 1e9;
        if (args.skin >= 0.0) options.skin = args.skin;
        if (!args.list_reuse.empty()) options.relative_reuse = args.list_reuse == "relative";
        status = hybridsph::run_case(MPI_COMM_WORLD, c, options);
      }
    }
  } catch (const hybridsph::CaseError& e) {
    if (rank == 0) fmt::print(stderr, "{}\n", e.what());
    status = 2;
  } catch (const UsageError& e) {
    if (rank == 0) fmt::print(stderr, "error: {}\n{}", e.what(), kUsage);
    status = 2;
  } catch (const std::invalid_argument& e) {
    // Set-up errors that every rank detects alike (e.g. more ranks than cell layers): the
    // command line was fine, so no usage text.
    if (rank == 0) fmt::print(stderr, "error: {}\n", e.what());
    status = 2;
  } catch (const hybridsph::CollectiveError& e) {
    // Thrown alike on every rank (e.g. a snapshot that cannot be written): said once.
    if (rank == 0) fmt::print(stderr, "error: {}\n", e.what());
    status = 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error on rank {}: {}\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return status;
}
