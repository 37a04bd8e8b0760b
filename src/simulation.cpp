#include "hybridsph/simulation.hpp"

#include "hybridsph/decomposition.hpp"
#include "hybridsph/grid.hpp"
#include "hybridsph/halo.hpp"
#include "hybridsph/io/checkpoint.hpp"
#include "hybridsph/io/fields.hpp"
#include "hybridsph/io/run_attributes.hpp"
#include "hybridsph/kernel.hpp"
#include "hybridsph/list_reuse.hpp"
#include "hybridsph/neighbours.hpp"
#include "hybridsph/output.hpp"
#include "hybridsph/report.hpp"
#include "hybridsph/scene.hpp"
#include "hybridsph/timers.hpp"
#include "io/checkpoint_check.hpp"
#include "io/collective.hpp"
#include "io/run_folder.hpp"
#include "methods/registry.hpp"
#include "schedule.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

namespace hybridsph {

namespace {

// ---------------------------------------------------------------------------------------------
// Checkpoint requests: SIGTERM and SIGUSR1 (what batch schedulers send before the time limit)
// only set this flag; the ranks agree on it in diagnose()'s reduction, every step.
// ---------------------------------------------------------------------------------------------

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int signal) {
  g_stop_signal = signal;
}

/// The handlers of one run, the previous ones given back at its end.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, &old_term_);
    sigaction(SIGUSR1, &action, &old_usr1_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  ~StopSignals() {
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGUSR1, &old_usr1_, nullptr);
    g_stop_signal = 0;
  }

 private:
  struct sigaction old_term_ {
  }, old_usr1_{};
};

// JSON readers of the checkpoint's loop state (nlohmann::json::exception on a wrong type).
std::int64_t json_int(const nlohmann::json& j) {
  return j.get<std::int64_t>();
}
std::string json_text(const nlohmann::json& j) {
  return j.get<std::string>();
}
std::vector<std::string> json_texts(const nlohmann::json& j) {
  return j.get<std::vector<std::string>>();
}

/// One collective for a record of sums and maxima: `sums` reduced with SUM, `maxes` with MAX,
/// over all ranks, in place (the diagnostics and the phase counters of a step: one reduction
/// where they took four). A user-defined operation on one element of a contiguous type, so
/// the MPI library never splits the record; its first entry says how many sums follow.
void sum_max_op(void* in, void* inout, int* len, MPI_Datatype* type) {
  int bytes = 0;
  MPI_Type_size(*type, &bytes);
  const auto n = static_cast<std::size_t>(bytes) / sizeof(double);
  const auto* a = static_cast<const double*>(in);
  auto* b = static_cast<double*>(inout);
  for (int e = 0; e < *len; ++e, a += n, b += n) {
    const auto nsum = static_cast<std::size_t>(a[0]);
    for (std::size_t k = 1; k <= nsum; ++k) b[k] += a[k];
    for (std::size_t k = 1 + nsum; k < n; ++k) b[k] = std::max(b[k], a[k]);
  }
}

void allreduce_sum_max(MPI_Comm comm, std::vector<double>& sums, std::vector<double>& maxes) {
  std::vector<double> record;
  record.reserve(1 + sums.size() + maxes.size());
  record.push_back(static_cast<double>(sums.size()));
  record.insert(record.end(), sums.begin(), sums.end());
  record.insert(record.end(), maxes.begin(), maxes.end());
  static MPI_Op op = [] {
    MPI_Op created;
    MPI_Op_create(&sum_max_op, /*commute=*/1, &created);
    return created;
  }();
  MPI_Datatype type;
  MPI_Type_contiguous(static_cast<int>(record.size()), MPI_DOUBLE, &type);
  MPI_Type_commit(&type);
  MPI_Allreduce(MPI_IN_PLACE, record.data(), 1, type, op, comm);
  MPI_Type_free(&type);
  std::copy(record.begin() + 1, record.begin() + 1 + static_cast<std::ptrdiff_t>(sums.size()),
            sums.begin());
  std::copy(record.begin() + 1 + static_cast<std::ptrdiff_t>(sums.size()), record.end(),
            maxes.begin());
}

/// What the ranks agree on each step about checkpoints (reduced with MAX: any rank's request).
/// A signal outranks the memory bound: its run ends "interrupted", which a job resubmits.
enum CheckpointRequest : int {
  kNoRequest = 0,
  kWallClockDue = 1,
  kMemoryOver = 2,
  kStopSignal = 3
};

/// This process's peak resident set so far [bytes].
double peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);  // kB on Linux
}

/// Conserved quantities and errors of the current state, reduced over ranks. `flag(i)` is the
/// watchdog's per-particle check: a positive key for a local fluid particle in trouble (the
/// smallest key over all ranks is returned in `worst`, 0 when none): it rides on the same
/// reduction, so the watchdog costs no extra message on a healthy step. So does `request`, this
/// rank's CheckpointRequest on entry, the largest over all ranks on return.
/// `gap(i)` is a local fluid particle's distance to the walls ({face, nearest wall particle},
/// in dx; Simulation::wall_gap): their minima ride on the same MAX reduction, negated.
/// With `counters`, the step's phase counters ride on it too (their sums and maxima over ranks
/// are returned in `counter_sums`, `counter_maxes`, in the key order of counters->sum, ->max):
/// the whole step then agrees on everything in one collective.
template <int D, class Flag, class Gap>
Diagnostics diagnose(MPI_Comm comm, const Particles<D>& p, const Case& c,
                     const PhaseList<D>& phases, Flag&& flag, Gap&& gap, double& worst,
                     int& request, const PhaseCounters* counters, std::vector<double>& counter_sums,
                     std::vector<double>& counter_maxes) {
  // [mass, momentum x3, kinetic, gravity potential, heat, phase potentials]
  std::array<double, 8> sum{};
  for (const auto& phase : phases) sum[7] += phase->potential_energy();
  // [max density error, -(smallest watchdog key), checkpoint request, -(smallest face
  // distance), -(smallest wall particle distance)], reduced with MAX
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::array<double, 5> max_err_key{0.0, -kInf, static_cast<double>(request), -kInf, -kInf};
  double& max_err = max_err_key[0];
  const Vec<D> g = c.effects.gravity ? from3<D>(*c.effects.gravity) : Vec<D>::Zero();
  for (std::size_t i = 0; i < p.n_local; ++i) {
    if (p.kind[i] != Kind::Fluid) continue;
    const double m = p.m[i];
    sum[0] += m;
    for (int k = 0; k < D; ++k) sum[1 + k] += m * p.v[i][k];
    sum[4] += 0.5 * m * p.v[i].squaredNorm();
    sum[5] -= m * g.dot(p.x[i]);
    if (p.has(Field::Energy)) sum[6] += m * p.u[i];
    if (p.has(Field::Density))
      max_err = std::max(max_err, (p.rho[i] - c.material.rho0) / c.material.rho0);
    if (const double key = flag(i); key > 0) max_err_key[1] = std::max(max_err_key[1], -key);
    if (c.walls.any()) {
      const std::array<double, 2> g_i = gap(i);
      max_err_key[3] = std::max(max_err_key[3], -g_i[0]);
      max_err_key[4] = std::max(max_err_key[4], -g_i[1]);
    }
  }
  std::vector<double> sums(sum.begin(), sum.end()), maxes(max_err_key.begin(), max_err_key.end());
  if (counters) {
    for (const auto& entry : counters->sum) sums.push_back(entry.second);
    for (const auto& entry : counters->max) maxes.push_back(entry.second);
  }
  allreduce_sum_max(comm, sums, maxes);
  std::copy_n(sums.begin(), sum.size(), sum.begin());
  std::copy_n(maxes.begin(), max_err_key.size(), max_err_key.begin());
  counter_sums.assign(sums.begin() + static_cast<std::ptrdiff_t>(sum.size()), sums.end());
  counter_maxes.assign(maxes.begin() + static_cast<std::ptrdiff_t>(max_err_key.size()),
                       maxes.end());
  worst = std::isfinite(max_err_key[1]) ? -max_err_key[1] : 0.0;
  request = static_cast<int>(max_err_key[2]);
  Diagnostics d;
  d.mass = sum[0];
  d.momentum = {sum[1], sum[2], sum[3]};
  d.kinetic = sum[4];
  d.gravity = sum[5];
  d.heat = sum[6];
  d.potential = sum[7];
  d.max_density_error = max_err;
  d.min_wall_distance = -max_err_key[3];
  d.min_wall_particle_distance = -max_err_key[4];
  return d;
}

/// Everything the step loop carries from one step to the next: with the particles and the
/// phases' own state, what a checkpoint must hold to continue.
struct LoopState {
  double time = 0.0;
  std::int64_t step = 0;
  Schedule outputs;  ///< the snapshots: k × output.interval from k = 0
  double max_density_error = 0.0;
  /// Smallest distance of a fluid particle to a wall face and to a wall particle over the run
  /// [dx] (Diagnostics), and the time of the first.
  double min_wall_distance = std::numeric_limits<double>::infinity();
  double min_wall_particle_distance = std::numeric_limits<double>::infinity();
  double min_wall_time = 0.0;
  /// Largest fluid speed at the start of any step (StepMaxima::v, the CFL's), and when.
  double max_speed = 0.0, max_speed_time = 0.0;
  /// Largest E(t) - E(0) of the booked total energy over the run's steps, and when.
  double max_energy_rise = -std::numeric_limits<double>::infinity();
  double max_energy_rise_time = 0.0;
  std::optional<Diagnostics> first;  ///< the state at t = 0 (drifts are measured against it)
  Diagnostics last{};
  Schedule checkpoint_times;  ///< k × output.checkpoint_interval from k = 1
  int checkpoints = 0;        ///< index of the next checkpoint file
  /// Fluid removed outside the domain (Simulation::remove_escaped()): how many particles, and
  /// the mass, momentum, kinetic, gravity and heat energy they carried when removed.
  std::int64_t removed = 0;
  Diagnostics removed_budget{};
  /// The watchdog found a fluid particle that escaped (exit_of()): the next step rebuilds the
  /// lists (and so removes it) whatever the Verlet skin says.
  bool rebuild_due = false;
};

template <int D>
class Simulation {
 public:
  static constexpr std::int64_t kSortInterval = 20;      ///< steps between re-sorts by cell
  static constexpr std::int64_t kBalanceInterval = 100;  ///< steps between balance checks

  Simulation(MPI_Comm comm, const Case& c, const RunOptions& options)
      : comm_(comm),
        case_(c),
        options_(options),
        resolved_(resolve(c)),
        kernel_(c.kernel.kind, resolved_.support) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &nranks_);
    case_yaml_ = options.case_yaml;
    case_overrides_ = options.case_overrides;
    if (case_yaml_.empty() && options.restart.empty()) {
      std::ifstream in(c.source);  // the case file as given (a checkpoint stores its text)
      std::ostringstream text;
      text << in.rdbuf();
      case_yaml_ = text.str();
    }
    if (resolved_.n_fluid == 0)
      throw c.error("fluid", "the scene holds no fluid particle", "at least one particle");
    if (!(resolved_.dt > 0))
      throw c.error("method.c0",
                    "no speed of sound can be derived (no gravity, no initial velocity)",
                    "method.c0 > 0 or time.dt");
    // A splash may rise out of an open tank: only a particle beyond the walls plus a support
    // radius plus a quarter of the domain's extent on that axis has escaped: through an open
    // side it is removed (remove_escaped()), next to a wall the watchdog stops the run.
    for (int k = 0; k < D; ++k) {
      watch_margin_[k] = resolved_.support + (c.walls.any() ? wall_layers(c) * c.dx : 0.0) +
                         0.25 * (c.domain.hi[k] - c.domain.lo[k]);
      walls_extent_[k] = compute_walls_extent(k);
    }
    if (rank_ == 0)
      for (const auto& w : resolved_warnings(c, resolved_)) std::fprintf(stderr, "%s\n", w.c_str());
    phases_ = build_phases<D>(c, resolved_);
    for (const auto& phase : phases_) {
      ghost_fields_ |= phase->reads();
      particle_fields_ |= phase->fields() | phase->reads();
    }
    particle_fields_ |= FieldSet{Field::Acceleration};
    step_fields_ = step_start_fields();
    // The neighbour count exists only when the output asks for it.
    const auto& out = c.output.fields;
    if (std::find(out.begin(), out.end(), "neighbours") != out.end())
      particle_fields_ |= FieldSet{Field::Neighbours};
    state_.outputs = Schedule(c.output.interval, 0);
    state_.checkpoint_times = Schedule(c.output.checkpoint_interval, 1);
    if (options_.restart.empty()) {
      identity_.run_id = io::broadcast_string(comm_, rank_ == 0 ? io::new_run_id() : "");
      identity_.case_hash = io::case_hash(case_yaml_, case_overrides_);
      set_up_domain();
    } else {
      load_checkpoint(options_.restart);
    }
  }

  int run() {
    const StopSignals signals;  // SIGTERM, SIGUSR1: a checkpoint at the end of the step
    prepare_output_dir();
    const std::size_t t_migrate = timers_.section("migrate");
    const std::size_t t_halo = timers_.section("halo");
    const std::size_t t_neigh = timers_.section("neighbours");
    const std::size_t t_select = timers_.section("neighbour-select");
    std::vector<std::size_t> t_phase;
    for (const auto& phase : phases_) t_phase.push_back(timers_.section(phase->name()));
    const std::size_t t_refresh = timers_.section("halo-refresh");
    const std::size_t t_int = timers_.section("integrate");
    const std::size_t t_diag = timers_.section("diagnostics");
    const std::size_t t_out = timers_.section("output");

    if (options_.progress) print_header();
    const double wall0 = MPI_Wtime();
    // This job's rate and ETA count its own steps: a restart's start from the checkpoint's.
    job_start_step_ = state_.step;
    job_start_time_ = state_.time;
    MPI_Pcontrol(1);  // a profiling library counts the step loop only (scripts/mpi_profile.c)
    double last_checkpoint_wall = wall0;
    double last_progress = wall0;
    LoopState& st = state_;
    const double t_end = case_.time.end;
    const double eps_t = 1e-12 * t_end;
    auto run_hook = [&](Hook hook, StepContext<D>& ctx) {
      for (std::size_t k = 0; k < phases_.size(); ++k) {
        if (phases_[k]->hook() != hook) continue;
        timers_.time(t_phase[k], [&] { phases_[k]->run(ctx); });
        const FieldSet refresh = phases_[k]->refresh_after();
        if (!refresh.empty()) timers_.time(t_refresh, [&] { halo_->refresh(particles_, refresh); });
      }
    };
    const bool post_integrate = std::any_of(phases_.begin(), phases_.end(), [](const auto& phase) {
      return phase->hook() == Hook::PostIntegrate;
    });

    for (;;) {
      // The step about to be taken, from the velocities and the accelerations of the last
      // step (known before the phases run: PCISPH and the hybrid's Newmark step need it); its
      // maxima also say whether the Verlet lists still hold.
      double dt = 0.0;
      StepMaxima maxima;
      timers_.time(t_int, [&] {
        maxima = step_maxima(st.step);
        if (maxima.v > st.max_speed) {
          st.max_speed = maxima.v;
          st.max_speed_time = st.time;
        }
        // The steps left to t_end share the remaining time evenly, so the run never ends on a
        // sliver of a step (PCISPH's pressure scales like 1/dt^2).
        const double remaining = t_end - st.time;
        dt = time_step(maxima);
        if (remaining > 0) dt = remaining / std::ceil(remaining / dt * (1.0 - 1e-12));
      });
      prepare_neighbours(st.step, maxima.moved, {t_migrate, t_halo, t_neigh, t_select});
      // The final evaluation: the state at t_end is evaluated for output, no step follows.
      const bool last =
          st.time + eps_t >= t_end || (case_.time.max_steps > 0 && st.step >= case_.time.max_steps);

      for (std::size_t i = 0; i < particles_.n_local; ++i) particles_.a[i].setZero();
      if (particles_.has(Field::EnergyRate))
        std::fill(particles_.du.begin(), particles_.du.end(), 0.0);
      StepContext<D> ctx{
          particles_,
          neighbours_,
          kernel_,
          comm_,
          [&](FieldSet f) { timers_.time(t_refresh, [&] { halo_->refresh(particles_, f); }); },
          dt,
          st.time,
          st.step,
          !last,
          {},
          resolved_.n_fluid};
      ctx.counters.max["neighbour_rebuild"] = rebuilt_ ? 1.0 : 0.0;  // total: rebuilds
      // total: the steps whose lists the relative criterion kept (RelativeListReuse)
      ctx.counters.max["lists_kept_relative"] = kept_relative_ ? 1.0 : 0.0;
      if (!last) check_fixed_step(maxima, st.step, st.time, ctx.counters);
      publish_balance(ctx.counters);
      // gas: Phase::prepare once, on the first step's halo and neighbours (initial u).
      if (st.step == 0 && options_.restart.empty())
        for (std::size_t k = 0; k < phases_.size(); ++k)
          timers_.time(t_phase[k], [&] { phases_[k]->prepare(ctx); });
      run_hook(Hook::PreForce, ctx);
      run_hook(Hook::Force, ctx);
      run_hook(Hook::PressureSolve, ctx);

      // Diagnostics of the state the phases just evaluated (positions of this step).
      Diagnostics diag;
      std::string diverged;      // the watchdog: a diverged state is reported, never written
      double worst = 0.0;        // the watchdog's smallest key over all ranks (0: none)
      int request = kNoRequest;  // checkpoint requests ride on the diagnostics' reduction
      std::vector<double> counter_sums, counter_maxes;  // the counters, reduced with them
      // The step's counters, recorded where the step ends (not on a diverged step).
      auto record_counters = [&] {
        if (post_integrate)
          counters_.add(comm_, ctx.counters);
        else
          counters_.add_reduced(ctx.counters, counter_sums, counter_maxes);
      };
      timers_.time(t_diag, [&] {
        if (options_.signal_at_step == st.step && rank_ == 0) std::raise(SIGUSR1);
        if (g_stop_signal != 0)
          request = kStopSignal;
        else if (options_.max_memory_per_rank > 0 &&
                 peak_resident_bytes() > options_.max_memory_per_rank)
          request = kMemoryOver;
        else if (options_.checkpoint_every_wall > 0 &&
                 MPI_Wtime() - last_checkpoint_wall >= options_.checkpoint_every_wall)
          request = kWallClockDue;
        // The counters are complete here unless a post-integrate phase adds to them.
        diag = diagnose(
            comm_, particles_, case_, phases_, [&](std::size_t i) { return watchdog_key(i); },
            [&](std::size_t i) { return wall_gap(i); }, worst, request,
            post_integrate ? nullptr : &ctx.counters, counter_sums, counter_maxes);
        if (!st.first) st.first = diag;
        diverged = watchdog(diag, *st.first, worst);
        // A fluid particle escaped (exit_of()): the next step rebuilds the lists, which
        // removes it (remove_escaped()).
        if (worst > 0 && static_cast<long long>(worst) / kIdRange == kEscaped)
          st.rebuild_due = true;
      });
      if (!diverged.empty()) {
        const bool left = static_cast<long long>(worst) / kIdRange == kLeftOpen;
        if (rank_ == 0)
          std::fprintf(stderr, "error: the run %s at step %lld, t = %.6g s: %s\n",
                       left ? "stopped" : "diverged", static_cast<long long>(st.step), st.time,
                       diverged.c_str());
        status_ = left ? "escaped" : "diverged";
        status_reason_ = diverged;
        break;
      }
      st.max_density_error = std::max(st.max_density_error, diag.max_density_error);
      if (diag.min_wall_distance < st.min_wall_distance) {
        st.min_wall_distance = diag.min_wall_distance;
        st.min_wall_time = st.time;
      }
      st.min_wall_particle_distance =
          std::min(st.min_wall_particle_distance, diag.min_wall_particle_distance);
      const double budget = diag.total() + st.removed_budget.total();  // with what left
      if (budget - st.first->total() > st.max_energy_rise) {
        st.max_energy_rise = budget - st.first->total();
        st.max_energy_rise_time = st.time;
      }
      st.last = diag;

      if (st.outputs.due(st.time, eps_t) || last) {
        timers_.time(t_out, [&] {
          if (particles_.has(Field::Neighbours))
            for (std::size_t i = 0; i < particles_.n_local; ++i)
              particles_.neighbours[i] = static_cast<double>(neighbours_.count(i));
          // This step's pairs are read no more (the next step selects its own): their room
          // goes to the snapshot's buffers instead of adding to the peak (issue 8). A
          // post-integrate phase would still read them.
          if (!post_integrate) neighbours_.release_pairs();
          write_output(st.time, st.step);
        });
        st.outputs.pass(st.time, eps_t);
      }
      if (last) {
        record_counters();
        break;
      }

      timers_.time(t_int, [&] { integrate(dt); });
      if (post_integrate) {
        timers_.time(t_refresh, [&] {
          halo_->refresh(particles_, {Field::Position, Field::Velocity});
        });
        run_hook(Hook::PostIntegrate, ctx);
      }
      record_counters();
      st.time += dt;
      ++st.step;

      if (options_.progress && rank_ == 0) {
        const double now = MPI_Wtime();
        if (now - last_progress >= 1.0) {
          last_progress = now;
          print_progress(st.step, st.time, dt, now - wall0);
        }
      }

      // Checkpoints, at the end of the step (the state the next step starts from): every
      // output.checkpoint_interval of simulated time, every --checkpoint-every-wall seconds,
      // and on SIGTERM / SIGUSR1, after which the run stops.
      const bool ends =
          st.time + eps_t >= t_end || (case_.time.max_steps > 0 && st.step >= case_.time.max_steps);
      bool interval_due = false;
      if (st.checkpoint_times.due(st.time, eps_t)) {
        interval_due = true;
        st.checkpoint_times.pass(st.time, eps_t);
      }
      const bool stops = request == kStopSignal || request == kMemoryOver;
      if (stops || (!ends && (interval_due || request == kWallClockDue))) {
        std::filesystem::path file;
        timers_.time(t_out, [&] {
          neighbours_.release_pairs();  // as for a snapshot
          file = save_checkpoint();
        });
        last_checkpoint_wall = MPI_Wtime();
        if (request == kStopSignal) {
          int signal = g_stop_signal;  // the signal rank 0 saw (another rank's may differ)
          MPI_Bcast(&signal, 1, MPI_INT, 0, comm_);
          const char* name = signal == SIGTERM   ? "SIGTERM"
                             : signal == SIGUSR1 ? "SIGUSR1"
                                                 : "a signal";
          status_ = "interrupted";
          status_reason_ = fmt::format("{} at step {}, t = {:.6g} s: checkpoint {} written", name,
                                       st.step, st.time, file.string());
          if (rank_ == 0)
            std::fprintf(stderr, "hybridsph: %s; continue with: hybridsph --restart %s\n",
                         status_reason_.c_str(), file.string().c_str());
          break;
        }
        if (request == kMemoryOver) {
          double peak = peak_resident_bytes();
          MPI_Allreduce(MPI_IN_PLACE, &peak, 1, MPI_DOUBLE, MPI_MAX, comm_);
          status_ = "memory";
          status_reason_ = fmt::format(
              "peak resident set {:.3g} GB on a rank, above --max-memory {:.3g} GB, at step {}, "
              "t = {:.6g} s: checkpoint {} written",
              peak / 1e9, options_.max_memory_per_rank / 1e9, st.step, st.time, file.string());
          if (rank_ == 0)
            std::fprintf(stderr,
                         "error: the run stopped: %s; continue on more ranks or with a larger "
                         "--max-memory: hybridsph --restart %s\n",
                         status_reason_.c_str(), file.string().c_str());
          break;
        }
      }
    }
    MPI_Pcontrol(0);
    if (rank_ == 0 && options_.progress) print_removals();  // those not reported yet
    const double wall = MPI_Wtime() - wall0;
    RunReport report = make_report(st.step, st.time, wall, *st.first, st.max_density_error);
    report.status = status_;
    report.status_reason = status_reason_;
    write_summary(comm_, options_.output_dir / "summary.json", report);
    if (rank_ == 0 && options_.progress) print_report(stdout, report);
    if (status_ == "interrupted") return kExitInterrupted;
    if (status_ == "memory") return kExitMemory;
    return status_ == "completed" ? 0 : kExitDiverged;
  }

 private:
  /// Whether `name` is a file a run writes (what --overwrite removes from an earlier run).
  static bool run_file(const std::string& name) {
    auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
    auto ends = [&](const char* p) {
      const std::string s(p);
      return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    return (starts("snapshot_") && (ends(".h5") || ends(".xmf") || ends(".tmp"))) ||
           starts("checkpoint_") || name == "series.xmf" || name == "walls.xmf" ||
           name == "summary.json" || name == "summary.json.tmp";
  }

  /// Makes the output folder ready before anything is written: a missing folder is created, an
  /// empty one used; one an earlier run owns (its kRunMarker) is used only with --overwrite,
  /// which first removes that run's files; anything else is refused. Collective: rank 0
  /// decides, every rank throws the same CaseError (exit status 2, nothing written).
  void prepare_output_dir() {
    namespace fs = std::filesystem;
    if (!options_.restart.empty()) return prepare_restart_dir();
    const fs::path dir = options_.output_dir;
    char refusal[512] = {0};
    if (rank_ == 0) {
      std::error_code ec;
      std::string why;
      bool ours = false;  // an earlier run's marker is there
      if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
        why = "it exists and is not a folder";
      } else if (fs::exists(dir, ec)) {
        ours = fs::exists(dir / kRunMarker, ec);
        bool other = false, earlier = false;
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
          const std::string name = entry.path().filename().string();
          if (name == kRunMarker) continue;
          (run_file(name) ? earlier : other) = true;
        }
        if (other && !ours)
          why = "it holds files that are not a hybridsph run's";
        else if (earlier && !options_.overwrite)
          why = "it holds an earlier run's output (--overwrite replaces it)";
        else if (earlier)
          for (const auto& entry : fs::directory_iterator(dir, ec))
            if (run_file(entry.path().filename().string())) fs::remove(entry.path(), ec);
      }
      if (why.empty()) {
        // The marker is created exclusively: of two runs started into one folder, one claims
        // it. --overwrite replaces the earlier run's claim.
        ec.clear();
        fs::create_directories(dir, ec);
        if (ec) why = "it cannot be created (" + ec.message() + ")";
        if (why.empty() && ours && options_.overwrite) fs::remove(dir / kRunMarker, ec);
        if (why.empty()) why = io::claim_folder(dir / kRunMarker, identity_);
        if (ours && !options_.overwrite && why.rfind("another run", 0) == 0)
          why += "; --overwrite replaces it";
      }
      std::snprintf(refusal, sizeof refusal, "%s", why.c_str());
    }
    MPI_Bcast(refusal, sizeof refusal, MPI_CHAR, 0, comm_);
    if (refusal[0] != 0)
      throw CaseError("--output", 0,
                      "error: --output " + dir.string() +
                          ": the folder cannot be used: " + refusal +
                          "; expected a new or empty folder, or --overwrite for an earlier "
                          "run's folder");
  }

  // -------------------------------------------------------------------------------------------
  // Checkpoint and restart (the file format: hybridsph/io/checkpoint.hpp). A checkpoint holds
  // the state the next step starts from: every particle array the run allocated (positions,
  // velocities, masses, accelerations incl. Newmark's a_prev, densities, pressures incl.
  // DFSPH's divergence pressure, internal energy, ...), the LoopState, the step counters, the
  // snapshot list (series.xmf continues), the phases' saved_state() and the case itself. Not
  // held, because no result depends on them: the storage order (sort_by_cell), the neighbour
  // lists and halos (rebuilt at the top of every step), the decomposition (re-cut from the
  // particles on the new rank count), the timers.
  // -------------------------------------------------------------------------------------------

  /// The checkpoint's name of each particle array this run holds (mass: no Field).
  std::vector<std::pair<std::string, std::optional<Field>>> checkpoint_columns() const {
    std::vector<std::pair<std::string, std::optional<Field>>> columns{{"mass", std::nullopt}};
    particles_.enabled().for_each([&](Field f) {
      static constexpr std::array<const char*, static_cast<std::size_t>(Field::Count)> names{
          "position",     "velocity",    "density",      "pressure",
          "energy",       "energy_rate", "acceleration", "acceleration_prev",
          "displacement", "clamped",     "neighbours",   "div_pressure",
          "smoothing",    "omega",       "av_alpha",     "div_velocity"};
      columns.emplace_back(names[static_cast<std::size_t>(f)], f);
    });
    return columns;
  }

  static std::string exact(double x) { return fmt::format("{:a}", x); }  // hexadecimal: exact
  static double exact(const nlohmann::json& j) {
    return std::strtod(json_text(j).c_str(), nullptr);
  }
  static nlohmann::json to_json(const Diagnostics& d) {
    return {{"mass", exact(d.mass)},
            {"momentum", {exact(d.momentum[0]), exact(d.momentum[1]), exact(d.momentum[2])}},
            {"kinetic", exact(d.kinetic)},
            {"gravity", exact(d.gravity)},
            {"potential", exact(d.potential)},
            {"heat", exact(d.heat)},
            {"max_density_error", exact(d.max_density_error)}};
  }
  /// A schedule from a checkpoint's state: its count, or for a checkpoint written before the
  /// counts, the count of the next due time it stored.
  static Schedule restored_schedule(const nlohmann::json& state, const char* count_key,
                                    const char* time_key, double interval) {
    if (state.contains(count_key)) return Schedule(interval, json_int(state.at(count_key)));
    return Schedule(interval, Schedule::count_of(exact(state.at(time_key)), interval));
  }
  static Diagnostics diagnostics_of(const nlohmann::json& j) {
    Diagnostics d;
    d.mass = exact(j.at("mass"));
    for (int k = 0; k < 3; ++k) d.momentum[k] = exact(j.at("momentum").at(k));
    d.kinetic = exact(j.at("kinetic"));
    d.gravity = exact(j.at("gravity"));
    d.potential = exact(j.at("potential"));
    d.heat = exact(j.at("heat"));
    d.max_density_error = exact(j.at("max_density_error"));
    return d;
  }

  /// Writes DIR/checkpoint_NNNNN.h5 of the state at the top of the next step (collective) and
  /// removes the one before the previous (two are kept). Returns its path.
  std::filesystem::path save_checkpoint() {
    LoopState& st = state_;
    const int index = st.checkpoints++;
    nlohmann::json state;
    state["time"] = exact(st.time);
    state["step"] = st.step;
    state["output_count"] = st.outputs.count();
    state["checkpoint_count"] = st.checkpoint_times.count();
    state["checkpoints"] = st.checkpoints;
    state["max_density_error"] = exact(st.max_density_error);
    state["min_wall_distance"] = exact(st.min_wall_distance);
    state["min_wall_particle_distance"] = exact(st.min_wall_particle_distance);
    state["min_wall_time"] = exact(st.min_wall_time);
    state["max_energy_rise"] = exact(st.max_energy_rise);
    state["max_energy_rise_time"] = exact(st.max_energy_rise_time);
    state["max_speed"] = exact(st.max_speed);
    state["max_speed_time"] = exact(st.max_speed_time);
    state["first"] = st.first ? to_json(*st.first) : nlohmann::json();
    state["last"] = to_json(st.last);
    state["rebalances"] = rebalances_;
    state["skin"] = exact(skin_);
    state["list_reuse"] = relative_reuse_ ? "relative" : "verlet";
    state["removed"] = st.removed;
    state["removed_budget"] = to_json(st.removed_budget);
    state["rebuild_due"] = st.rebuild_due;
    nlohmann::json& counters = state["counters"] = nlohmann::json::object();
    for (const auto& [name, series] : counters_.series())
      counters[name] = {
          {"total", exact(series.total)}, {"max", exact(series.max)}, {"steps", series.steps}};
    nlohmann::json& snapshots = state["snapshots"] = nlohmann::json::array();
    for (const auto& info : snapshots_)
      snapshots.push_back({{"index", info.index},
                           {"time", exact(info.time)},
                           {"step", info.step},
                           {"fluid", info.fluid_count}});
    nlohmann::json& phases = state["phases"] = nlohmann::json::array();
    for (const auto& phase : phases_) {
      nlohmann::json values = nlohmann::json::object();
      for (const auto& [key, value] : phase->saved_state()) values[key] = exact(value);
      phases.push_back({{"name", phase->name()}, {"state", values}});
    }

    std::vector<SnapshotGroup> groups;
    groups.push_back({"fluid", resolved_.n_fluid, {}, {}});
    if (case_.walls.any()) groups.push_back({"wall", resolved_.n_wall, {}, {}});
    const auto columns = checkpoint_columns();
    for (auto& g : groups) {
      const Kind kind = g.name == "fluid" ? Kind::Fluid : Kind::Wall;
      std::size_t fluid = 0;  // walls do not move: their build position is their position
      for (const auto& [name, field] : columns)
        g.fields.push_back({name, field && is_vector_field(*field) ? 3 : 1, {}});
      if (skin_ > 0) g.fields.push_back({"position_at_build", 3, {}});
      for (std::size_t i = 0; i < particles_.n_local; ++i) {
        if (particles_.kind[i] != kind) continue;
        g.id.push_back(particles_.id[i]);
        for (std::size_t c = 0; c < columns.size(); ++c) {
          auto& out = g.fields[c].data;
          const auto& field = columns[c].second;
          if (!field) {
            out.push_back(particles_.m[i]);
          } else if (is_vector_field(*field)) {
            const Vec<D>& value = particles_.vec(*field)[i];
            for (int k = 0; k < 3; ++k) out.push_back(k < D ? value[k] : 0.0);
          } else {
            out.push_back(particles_.scalar(*field)[i]);
          }
        }
        if (skin_ > 0) {  // the Verlet lists' build positions (the fluid's, in local order)
          const Vec<D>& xb =
              kind == Kind::Fluid ? neighbours_.build_positions()[fluid++] : particles_.x[i];
          for (int k = 0; k < 3; ++k) g.fields.back().data.push_back(k < D ? xb[k] : 0.0);
        }
      }
    }
    SnapshotInfo info{index, st.time, st.step, D, run_attributes(case_, resolved_)};
    info.attributes.push_back({"checkpoint.version", kCheckpointVersion});
    info.attributes.push_back({"checkpoint.ranks", static_cast<std::int64_t>(nranks_)});
    info.attributes.push_back({"checkpoint.case_yaml", case_yaml_});
    info.attributes.push_back({"checkpoint.case_source", case_.source});
    info.attributes.push_back(
        {"checkpoint.case_overrides", nlohmann::json(case_overrides_).dump()});
    info.attributes.push_back({"checkpoint.state", state.dump()});
    info.attributes.push_back({"checkpoint.run_id", identity_.run_id});
    info.attributes.push_back({"checkpoint.case_hash", identity_.case_hash});
    info.attributes.push_back(
        {"checkpoint.digests", io::checkpoint_digests(comm_, groups, info.attributes)});
    const std::filesystem::path file = write_checkpoint(comm_, options_.output_dir, info, groups);
    if (rank_ == 0 && index >= 2) {
      std::error_code ec;
      std::filesystem::remove(checkpoint_path(options_.output_dir, index - 2), ec);
    }
    return file;
  }

  /// The run identity a checkpoint carries (one written before identities: no id), checked
  /// against the case it stores.
  template <class Refuse>
  void restore_identity(const CheckpointData& data, const Refuse& refuse) {
    identity_.run_id = text_attribute(data.attributes, "checkpoint.run_id");
    identity_.case_hash = io::case_hash(case_yaml_, case_overrides_);
    const std::string stored = text_attribute(data.attributes, "checkpoint.case_hash");
    if (!stored.empty() && stored != identity_.case_hash)
      throw refuse("its case differs from the case hash it stores (the file is damaged)");
  }

  /// Sets the run up from a checkpoint (collective): the domain, this rank's block of the
  /// checkpoint's particles (the first migrate() sends each to its owner on this rank count),
  /// and every piece of loop and phase state save_checkpoint() wrote. Errors: CaseError
  /// ("--restart"), alike on every rank.
  void load_checkpoint(const std::filesystem::path& file) {
    auto refuse = [&](const std::string& why) {
      return CaseError("--restart", 0, "error: --restart " + file.string() + ": " + why);
    };
    // A checkpoint that cannot be read, or is not whole, is refused before the folder changes.
    CheckpointData data;
    try {
      data = read_checkpoint(comm_, file);
    } catch (const CollectiveError& e) {
      throw refuse(std::string("it cannot be read (the file is damaged?): ") + e.what());
    }
    if (const std::string damage = io::checkpoint_damage(comm_, data); !damage.empty())
      throw refuse(damage + "; restart from the checkpoint before it");
    auto text = [&](const char* key) {
      const auto it = data.attributes.find(key);
      if (it == data.attributes.end() || !std::holds_alternative<std::string>(it->second))
        throw refuse(fmt::format("the checkpoint lacks its attribute {}", key));
      return std::get<std::string>(it->second);
    };
    const auto dim = data.attributes.find("dimension");
    if (dim == data.attributes.end() || dim->second != SnapshotAttribute::Value(std::int64_t{D}))
      throw refuse(fmt::format("the checkpoint is not of a {}D run", D));
    case_yaml_ = text("checkpoint.case_yaml");
    LoopState& st = state_;
    try {
      case_overrides_ = json_texts(nlohmann::json::parse(text("checkpoint.case_overrides")));
      restore_identity(data, refuse);
      const nlohmann::json state = nlohmann::json::parse(text("checkpoint.state"));
      st.time = exact(state.at("time"));
      st.step = json_int(state.at("step"));
      restart_step_ = st.step;
      st.outputs = restored_schedule(state, "output_count", "next_output", case_.output.interval);
      st.checkpoint_times = restored_schedule(state, "checkpoint_count", "next_checkpoint",
                                              case_.output.checkpoint_interval);
      st.checkpoints = static_cast<int>(json_int(state.at("checkpoints")));
      st.max_density_error = exact(state.at("max_density_error"));
      if (state.contains("min_wall_distance")) {  // checkpoints from before issue 10: absent
        st.min_wall_distance = exact(state.at("min_wall_distance"));
        st.min_wall_particle_distance = exact(state.at("min_wall_particle_distance"));
        st.min_wall_time = exact(state.at("min_wall_time"));
        st.max_energy_rise = exact(state.at("max_energy_rise"));
        st.max_energy_rise_time = exact(state.at("max_energy_rise_time"));
      }
      if (state.contains("max_speed")) {  // checkpoints from before 2026-12-22: absent
        st.max_speed = exact(state.at("max_speed"));
        st.max_speed_time = exact(state.at("max_speed_time"));
      }
      if (!state.at("first").is_null()) st.first = diagnostics_of(state.at("first"));
      st.last = diagnostics_of(state.at("last"));
      rebalances_ = static_cast<int>(json_int(state.at("rebalances")));
      // The lists' reuse schedule depends on the skin: the interrupted run's, not --skin.
      skin_ = exact(state.at("skin"));
      // Checkpoints from before the relative criterion (2026-12-22): the Verlet criterion alone.
      relative_reuse_ = state.value("list_reuse", std::string("verlet")) == "relative";
      if (state.contains("removed")) {  // checkpoints from before the removal: absent
        st.removed = json_int(state.at("removed"));
        st.removed_budget = diagnostics_of(state.at("removed_budget"));
        st.rebuild_due = state.at("rebuild_due").get<bool>();
        resolved_.n_fluid -= st.removed;  // the checkpoint's fluid rows
      }
      std::map<std::string, StepCounters::Series> series;
      for (const auto& [name, value] : state.at("counters").items())
        series[name] = StepCounters::Series{exact(value.at("total")), exact(value.at("max")),
                                            json_int(value.at("steps"))};
      counters_.restore(std::move(series));
      for (const auto& entry : state.at("snapshots")) {
        snapshots_.push_back({static_cast<int>(json_int(entry.at("index"))),
                              exact(entry.at("time")), json_int(entry.at("step")), D,
                              run_attributes(case_, resolved_)});
        if (entry.contains("fluid")) snapshots_.back().fluid_count = json_int(entry.at("fluid"));
      }
      const auto& phases = state.at("phases");
      if (phases.size() != phases_.size())
        throw refuse("its phases differ from the case's (another build or case)");
      for (std::size_t k = 0; k < phases_.size(); ++k) {
        if (json_text(phases[k].at("name")) != phases_[k]->name())
          throw refuse("its phases differ from the case's (another build or case)");
        std::map<std::string, double> values;
        for (const auto& [key, value] : phases[k].at("state").items()) values[key] = exact(value);
        phases_[k]->restore_state(values);
      }
    } catch (const nlohmann::json::exception& e) {
      throw refuse(fmt::format("its loop state cannot be read ({})", e.what()));
    }

    list_needs();
    set_up_grid();
    particles_.enable(particle_fields_);
    const auto columns = checkpoint_columns();
    std::vector<Vec<D>> at_build;  // the positions of the last list build (skin > 0)
    for (const auto& g : data.groups) {
      const Kind kind = g.name == "fluid" ? Kind::Fluid : Kind::Wall;
      const std::int64_t expected = kind == Kind::Fluid ? resolved_.n_fluid : resolved_.n_wall;
      if (g.global_count != expected)
        throw refuse(
            fmt::format("it holds {} {} particles, the case {}", g.global_count, g.name, expected));
      const std::vector<double>* build = g.field("position_at_build");
      if (skin_ > 0 && build == nullptr)
        throw refuse(fmt::format("it lacks the {} array position_at_build", g.name));
      if (g.names.size() != columns.size() + (skin_ > 0 ? 1 : 0))
        throw refuse(fmt::format("its {} arrays differ from what the case's phases hold", g.name));
      std::vector<const std::vector<double>*> source;
      for (const auto& [name, field] : columns) {
        source.push_back(g.field(name));
        if (source.back() == nullptr)
          throw refuse(fmt::format("it lacks the {} array {}", g.name, name));
      }
      for (std::size_t row = 0; row < g.id.size(); ++row) {
        const std::size_t i =
            particles_.push_back(Vec<D>::Zero(), Vec<D>::Zero(), 0.0, g.id[row], kind);
        for (std::size_t c = 0; c < columns.size(); ++c) {
          const auto& field = columns[c].second;
          if (!field) {
            particles_.m[i] = (*source[c])[row];
          } else if (is_vector_field(*field)) {
            for (int k = 0; k < D; ++k) particles_.vec(*field)[i][k] = (*source[c])[3 * row + k];
          } else {
            particles_.scalar(*field)[i] = (*source[c])[row];
          }
        }
        if (skin_ > 0) {
          at_build.emplace_back();
          for (int k = 0; k < D; ++k) at_build.back()[k] = (*build)[3 * row + k];
        }
      }
    }
    particles_.n_local = particles_.size();
    if (skin_ <= 0) {  // lists rebuilt every step: the first migrate() sends each to its owner
      decomposition_ = decompose(particles_.x, work_of(particles_.kind));
      halo_ = std::make_unique<Halo<D>>(comm_, grid_, decomposition_);
      return;
    }
    // Verlet lists: the first step rebuilds them from the positions of the interrupted run's
    // last build (prepare_neighbours()), as that run did. Each particle goes to the owner of
    // its build position now, with that position.
    decomposition_ = decompose(at_build, work_of(particles_.kind));
    halo_ = std::make_unique<Halo<D>>(comm_, grid_, decomposition_);
    const FieldSet fields = particles_.enabled();
    std::vector<std::vector<double>> send(static_cast<std::size_t>(nranks_));
    for (std::size_t i = 0; i < particles_.n_local; ++i) {
      Vec<D> xb = at_build[i];
      grid_.wrap(xb);  // a no-op: the build position was wrapped by that build's migrate()
      auto& out = send[static_cast<std::size_t>(decomposition_.owner(grid_.owning_cell(xb)))];
      particles_.pack(i, fields, Vec<D>::Zero(), out);
      for (int k = 0; k < D; ++k) out.push_back(at_build[i][k]);
    }
    std::vector<int> counts(static_cast<std::size_t>(nranks_)), recv_counts(counts.size());
    std::vector<int> displs(counts.size()), recv_displs(counts.size());
    std::vector<double> flat;
    for (int r = 0; r < nranks_; ++r) {
      displs[r] = static_cast<int>(flat.size());
      counts[r] = static_cast<int>(send[r].size());
      flat.insert(flat.end(), send[r].begin(), send[r].end());
    }
    MPI_Alltoall(counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_);
    int total = 0;
    for (int r = 0; r < nranks_; ++r) {
      recv_displs[r] = total;
      total += recv_counts[r];
    }
    std::vector<double> recv(static_cast<std::size_t>(total));
    MPI_Alltoallv(flat.data(), counts.data(), displs.data(), MPI_DOUBLE, recv.data(),
                  recv_counts.data(), recv_displs.data(), MPI_DOUBLE, comm_);
    const std::size_t record = Particles<D>::record_size(fields) + D;
    const std::size_t n = recv.size() / record;
    particles_.n_local = 0;
    particles_.resize(0);
    particles_.resize(n);
    particles_.n_local = n;
    restart_build_.assign(n, Vec<D>::Zero());
    const double* in = recv.data();
    for (std::size_t i = 0; i < n; ++i) {
      in = particles_.unpack(i, fields, in);
      for (int k = 0; k < D; ++k) restart_build_[i][k] = *in++;
    }
  }

  /// Why a restart cannot continue in `dir` (empty: it can): not a run's folder, another run's
  /// (the marker's id is not the checkpoint's), or not writable.
  std::string restart_folder_refusal(const std::filesystem::path& dir) const {
    std::error_code ec;
    if (!std::filesystem::exists(dir / kRunMarker, ec))
      return dir.string() + " is not a hybridsph run's output folder (no " + kRunMarker + ")";
    const io::RunIdentity owner = io::read_marker(dir / kRunMarker);
    if (owner.run_id != identity_.run_id)
      return fmt::format(
          "the checkpoint belongs to run {} but the folder {} to run {}: a checkpoint restarts "
          "only in its own run's folder",
          identity_.run_id.empty() ? "(none)" : identity_.run_id, dir.string(),
          owner.run_id.empty() ? "(none)" : owner.run_id);
    if (const std::string why = io::unwritable(dir); !why.empty())
      return "its folder " + dir.string() + " cannot be written (" + why + ")";
    return {};
  }

  /// A restart continues in its checkpoint's folder, which a run must own (kRunMarker): the
  /// files the interrupted run wrote after the checkpoint (later snapshots and checkpoints,
  /// summary.json, .tmp files) are removed first. Collective, like prepare_output_dir().
  void prepare_restart_dir() {
    namespace fs = std::filesystem;
    const fs::path dir = options_.output_dir;
    char refusal[512] = {0};
    if (rank_ == 0) {
      std::error_code ec;
      const std::string why = restart_folder_refusal(dir);
      if (!why.empty()) {
        std::snprintf(refusal, sizeof refusal, "%s",
                      ("error: --restart " + options_.restart.string() + ": " + why).c_str());
      } else {
        auto index_after = [](const std::string& name, const std::string& prefix) {
          if (name.rfind(prefix, 0) != 0 || name.size() < prefix.size() + 5) return -1;
          const std::string digits = name.substr(prefix.size(), 5);
          if (!std::all_of(digits.begin(), digits.end(),
                           [](char ch) { return ch >= '0' && ch <= '9'; }))
            return -1;
          return std::stoi(digits);
        };
        for (const auto& entry : fs::directory_iterator(dir, ec)) {
          const std::string name = entry.path().filename().string();
          const bool stale =
              index_after(name, "snapshot_") >= static_cast<int>(snapshots_.size()) ||
              index_after(name, "checkpoint_") >= state_.checkpoints || name == "summary.json" ||
              (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0);
          if (stale && run_file(name)) fs::remove(entry.path(), ec);
        }
      }
    }
    MPI_Bcast(refusal, sizeof refusal, MPI_CHAR, 0, comm_);
    if (refusal[0] != 0) throw CaseError("--restart", 0, refusal);
  }

  // The watchdog's per-particle triggers, in this order of priority, as keys code * 2^40 + id
  // (exact in a double, and the smallest one names the first trigger of the lowest id).
  /// The sides of the domain box, as the case names them (2 * axis + 0 low, + 1 high).
  static constexpr std::array<const char*, 6> kSides{"x-", "x+", "y-", "y+", "z-", "z+"};
  /// The watchdog's triggers, the fatal ones first (the smallest key wins the reduction):
  /// kLeftOpen is kEscaped under `escape: stop`.
  enum WatchCode : long long {
    kNonFinite = 1,
    kOutside = 2,
    kTooFast = 3,
    kLeftOpen = 4,
    kEscaped = 5
  };
  static constexpr long long kIdRange = 1LL << 40;

  /// A speed no particle of a healthy run reaches (Resolved::speed_bound, from the method).
  double speed_limit() const { return resolved_.speed_bound; }

  /// A local fluid particle's distance to the walls, in units of dx (issue 10, "walls that
  /// hold"; docs/method.md, "Walls"): {signed distance to the nearest walled face of the domain
  /// box (negative: past the face; a face counts only where the particle lies within the
  /// walls' extent on the other axes, so a splash above an open tank's side wall is not "in"
  /// it), distance to the nearest boundary particle among this step's pairs (infinite beyond
  /// the support)}. The boundary particles nearest a flat wall sit dx/2 behind its face, so
  /// for those walls the second minus 1/2 is the face distance overestimated by at most
  /// sqrt((d + 1/2)^2 + 1/4) - (d + 1/2) <= 0.21 (a particle between two wall columns); it also
  /// covers walls that are not domain faces (obstacles).
  /// The walls' extent on axis j: the domain box, widened beyond each walled side by the
  /// walls' depth plus a spacing to spare (a particle above an open tank's side wall lies
  /// beside no wall). wall_gap() and exit_of() test "beside a wall" with it.
  /// Set once (the constructor: the case's walls never move); the diagnostics read it for
  /// every fluid particle every step.
  std::array<double, 2> walls_extent(int j) const { return walls_extent_[j]; }
  std::array<double, 2> compute_walls_extent(int j) const {
    const double thick = (wall_layers(case_) + 1) * case_.dx;
    return {case_.domain.lo[j] - (case_.walls.sides[2 * j] ? thick : 0.0),
            case_.domain.hi[j] + (case_.walls.sides[2 * j + 1] ? thick : 0.0)};
  }

  std::array<double, 2> wall_gap(std::size_t i) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const Vec<D>& x = particles_.x[i];
    const double dx = case_.dx;
    double face = kInf;
    std::array<bool, D> inside;  // within the walls' extent on that axis
    for (int j = 0; j < D; ++j) {
      const auto [lo, hi] = walls_extent(j);
      inside[j] = x[j] >= lo && x[j] <= hi;
    }
    for (int k = 0; k < D; ++k)
      for (int side = 0; side < 2; ++side) {
        if (!case_.walls.sides[2 * k + side]) continue;
        bool within = true;
        for (int j = 0; j < D; ++j) within = within && (j == k || inside[j]);
        if (within)
          face = std::min(face, side == 0 ? x[k] - case_.domain.lo[k] : case_.domain.hi[k] - x[k]);
      }
    double near2 = kInf;
    if (near_wall_[i])  // no boundary particle among its pairs otherwise (after_build())
      neighbours_.for_each(i, [&](std::uint32_t j, std::size_t) {
        if (particles_.kind[j] != Kind::Fluid)
          near2 = std::min(near2, (x - particles_.x[j]).squaredNorm());
      });
    return {face / dx, std::sqrt(near2) / dx};
  }

  /// How a (finite) fluid particle at x stands against the watchdog's margin (watch_margin_,
  /// beyond the domain box on each non-periodic axis). `side`: -1 within the margin everywhere,
  /// else a side it is past by more than the margin (2 * axis + 0 for low, + 1 for high).
  /// `through_wall`: it is past the margin of a walled side and lies within the walls' extent
  /// on every other axis (walls_extent(), as wall_gap()), so it went through that wall; `side` is
  /// then that wall's. Otherwise it left through an open side (no wall, not periodic), or went over
  /// a wall's top and fell outside it: it escaped (removed, remove_escaped()).
  struct Exit {
    int side = -1;
    bool through_wall = false;
  };
  Exit exit_of(const Vec<D>& x) const {
    const auto& walled = case_.walls.sides;
    Exit e;
    for (int k = 0; k < D; ++k) {
      if (case_.periodic[k]) continue;
      for (int s = 0; s < 2; ++s) {
        const bool past = s == 0 ? x[k] < grid_.lo()[k] - watch_margin_[k]
                                 : x[k] > grid_.hi()[k] + watch_margin_[k];
        if (!past) continue;
        if (e.side < 0) e.side = 2 * k + s;
        if (!walled[2 * k + s] || e.through_wall) continue;
        bool within = true;
        for (int j = 0; j < D; ++j) {
          if (j == k || case_.periodic[j]) continue;
          const auto [lo, hi] = walls_extent(j);
          within = within && x[j] >= lo && x[j] <= hi;
        }
        if (within) e = {2 * k + s, true};
      }
    }
    return e;
  }

  /// 0 for a healthy local fluid particle, else its watchdog key: a non-finite position,
  /// velocity or acceleration; outside the domain by more than the wall thickness plus one
  /// support radius plus a quarter of the domain (watch_margin_) through a wall (exit_of());
  /// faster than speed_limit(); outside by more than that margin otherwise (kEscaped: not an
  /// error, removed at the next list build, remove_escaped()). The fatal codes are smaller,
  /// so they win the reduction.
  double watchdog_key(std::size_t i) const {
    if (particles_.kind[i] != Kind::Fluid) return 0.0;
    const Vec<D>& x = particles_.x[i];
    long long code = 0;
    if (!x.allFinite() || !particles_.v[i].allFinite() || !particles_.a[i].allFinite()) {
      code = kNonFinite;
    } else {
      const Exit exit = exit_of(x);
      const double v_limit = speed_limit();
      if (exit.through_wall)
        code = kOutside;
      else if (v_limit > 0 && particles_.v[i].squaredNorm() > v_limit * v_limit)
        code = kTooFast;
      else if (exit.side >= 0)
        code = case_.escape == Case::Escape::Stop ? kLeftOpen : kEscaped;
    }
    return code == 0 ? 0.0 : static_cast<double>(code * kIdRange + particles_.id[i]);
  }

  /// The watchdog's verdict on the state the phases just evaluated: "" or what went wrong, the
  /// same text on every rank (collective only when something did). `worst` is the smallest
  /// watchdog key over all ranks (0: none). Besides the per-particle triggers: the energy
  /// budget grown past its start by more than the larger of the initial kinetic energy plus
  /// M v_ref^2 / 2 and |E(0)| (physical runs lose energy to viscosity or book it as heat).
  std::string watchdog(const Diagnostics& d, const Diagnostics& first, double worst) const {
    if (worst > 0 && static_cast<long long>(worst) / kIdRange != kEscaped) {
      const auto key = static_cast<long long>(worst);
      const long long code = key / kIdRange, id = key % kIdRange;
      // The particle's position and speed, from the rank that holds it.
      std::array<double, 4> where{0, 0, 0, 0};
      for (std::size_t i = 0; i < particles_.n_local; ++i)
        if (particles_.kind[i] == Kind::Fluid && particles_.id[i] == id) {
          const auto x3 = to3<D>(particles_.x[i]);
          where = {x3[0], x3[1], x3[2], particles_.v[i].norm()};
        }
      MPI_Allreduce(MPI_IN_PLACE, where.data(), 4, MPI_DOUBLE, MPI_SUM, comm_);
      if (code == kLeftOpen) {
        Vec<D> x;
        for (int k = 0; k < D; ++k) x[k] = where[static_cast<std::size_t>(k)];
        const int side = exit_of(x).side;
        return fmt::format(
            "fluid particle {} left the domain past side {} ({}) at ({:.4g}, {:.4g}, {:.4g}) m, "
            "{:.4g} m/s, and the case says escape: stop (escape: remove, the default, removes "
            "such fluid and goes on)",
            id, side >= 0 ? kSides[side] : "?",
            side >= 0 && case_.walls.sides[side] ? "over its wall" : "open", where[0], where[1],
            where[2], where[3]);
      }
      char buf[400];
      const char* what = code == kNonFinite ? "a non-finite position, velocity or acceleration"
                         : code == kOutside ? "it left the domain through a wall"
                                            : "its speed exceeds the watchdog's bound";
      std::snprintf(buf, sizeof buf,
                    "fluid particle %lld: %s (position (%.4g, %.4g, %.4g) m, speed %.4g m/s; "
                    "speed bound %.4g m/s); reduce time.dt or time.cfl",
                    id, what, where[0], where[1], where[2], where[3], speed_limit());
      return buf;
    }
    // The fluid removed outside the domain took its energy with it (remove_escaped()).
    const double e0 = first.total(), e = d.total() + state_.removed_budget.total();
    const double fluid_mass = resolved_.fluid_mass;
    const double scale = std::max(
        first.kinetic + 0.5 * fluid_mass * resolved_.v_ref * resolved_.v_ref, std::abs(e0));
    if (!std::isfinite(e) || (scale > 0 && e - e0 > scale)) {
      char buf[300];
      std::snprintf(buf, sizeof buf,
                    "the energy budget grew from %.6g J to %.6g J (bound: +%.4g J); reduce "
                    "time.dt or time.cfl",
                    e0, e, scale);
      return buf;
    }
    return "";
  }

  // --- Neighbour search with Verlet lists (issue 8) ----------------------------------------
  // Ghosts, candidate lists and the particles' storage order stay fixed between rebuilds; a
  // rebuild (migration, balance, sort, halo build, candidate search) happens on the step where
  // some particle on some rank has moved more than half the skin since the last one (a MAX
  // reduction) and, unless --list-reuse verlet, the relative criterion (RelativeListReuse)
  // cannot keep the lists either: the same step on every rank, as bitwise rank independence
  // needs. In between, only the ghosts' fields are refreshed. Every step selects the pairs
  // inside the support.

  /// Whether the lists built at the last rebuild still hold every pair within the support,
  /// given the largest displacement since that build over all ranks (StepMaxima::moved).
  /// Failing that, the relative criterion (RelativeListReuse, unless --list-reuse verlet):
  /// collective, the same answer on every rank, at the steps where the Verlet criterion fails.
  bool lists_valid(std::int64_t step, double moved) {
    kept_relative_ = false;
    if (step == 0 || skin_ <= 0.0 || state_.rebuild_due) return false;
    if (2.0 * moved <= skin_) return true;
    if (!reuse_) return false;
    kept_relative_ = reuse_->holds(comm_, particles_, neighbours_.build_positions(), skin_);
    return kept_relative_;
  }

  /// What a step needs to know from every rank before it starts, in one MAX reduction: the
  /// largest displacement since the last list build (Verlet lists), the fastest fluid
  /// particle, the largest acceleration and the phases' own step limit (negated). One
  /// collective instead of two (the rebuild check and time_step() each had their own).
  struct StepMaxima {
    double moved = 0.0, v = 0.0, a = 0.0, limit = std::numeric_limits<double>::infinity();
  };
  StepMaxima step_maxima(std::int64_t step) const {
    double limit = std::numeric_limits<double>::infinity();
    for (const auto& phase : phases_) limit = std::min(limit, phase->time_step_limit());
    std::array<double, 4> m{0.0, 0.0, 0.0, -limit};
    // No lists yet at step 0, nor on a restart's first step (prepare_neighbours() measures
    // that one after rebuilding the saved lists).
    if (step != 0 && skin_ > 0.0 && step != restart_step_)
      m[0] = neighbours_.displacement(particles_);
    for (std::size_t i = 0; i < particles_.n_local; ++i) {
      if (particles_.kind[i] != Kind::Fluid) continue;
      m[1] = std::max(m[1], particles_.v[i].norm());
      m[2] = std::max(m[2], particles_.a[i].norm());
    }
    MPI_Allreduce(MPI_IN_PLACE, m.data(), 4, MPI_DOUBLE, MPI_MAX, comm_);
    return {m[0], m[1], m[2], -m[3]};
  }

  /// What the refresh at the start of a step without a rebuild sends: positions and
  /// velocities (the pair selection and every phase read them), and each field some phase
  /// reads on ghosts (Phase::reads()) before an earlier phase of the step has refreshed it
  /// (Phase::refresh_after()), in the order the phases run. A field refreshed before any
  /// phase reads it would travel twice, the first copy unread: WCSPH's density and pressure
  /// (recomputed and refreshed by its first phase), a quarter of that refresh's volume.
  FieldSet step_start_fields() const {
    FieldSet needed{Field::Position, Field::Velocity}, fresh;
    for (const Hook hook : {Hook::PreForce, Hook::Force, Hook::PressureSolve, Hook::PostIntegrate})
      for (const auto& phase : phases_) {
        if (phase->hook() != hook) continue;
        needed |= phase->reads().without(fresh);
        fresh |= phase->refresh_after();
      }
    return needed;
  }

  /// Timer sections: migrate, halo, neighbours (candidate search), neighbour-select.
  void prepare_neighbours(std::int64_t step, double moved, std::array<std::size_t, 4> timer) {
    const auto [t_migrate, t_halo, t_neigh, t_select] = timer;
    if (skin_ > 0 && step == restart_step_) {
      // A restart's first step: the lists of the interrupted run's last build.
      auto swap = [&] {
        for (std::size_t i = 0; i < particles_.n_local; ++i)
          std::swap(particles_.x[i], restart_build_[i]);
      };
      timers_.time(t_halo, [&] {
        swap();
        halo_->build(particles_, ghost_fields_);
      });
      timers_.time(t_neigh, [&] {
        neighbours_.build(particles_, grid_, resolved_.support + skin_, wall_lists_);
        after_build();
      });
      timers_.time(t_halo, [&] {
        swap();
        restart_build_.clear();
        halo_->refresh(particles_, ghost_fields_ | FieldSet{Field::Position, Field::Velocity});
      });
      restart_step_ = -1;
      // The interrupted run rebuilt here if its lists could not be kept (lists_valid(): the
      // Verlet criterion, then the relative one): then so does this one (the candidates' order
      // follows the cells at the build, so keeping the old lists would change the order of the
      // sums). step_maxima() could not measure that displacement before the lists existed: measured
      // here, once.
      moved = neighbours_.displacement(particles_);
      MPI_Allreduce(MPI_IN_PLACE, &moved, 1, MPI_DOUBLE, MPI_MAX, comm_);
      bool keep = false;
      timers_.time(t_neigh, [&] { keep = lists_valid(step, moved); });
      rebuilt_ = true;  // either way: the lists were built on this step
      if (keep) {
        timers_.time(t_select, [&] {
          neighbours_.select(particles_, kernel_, cache_w_, cache_g_, summed_density());
        });
        pairs_ += static_cast<double>(neighbours_.total_pairs());
        track_memory();
        return;
      }
    } else {
      // The relative criterion's test counts as neighbour search ("neighbours").
      timers_.time(t_neigh, [&] { rebuilt_ = !lists_valid(step, moved); });
    }
    if (rebuilt_) {
      // The last step's lists are read no more (rebalance() reads the pair counts only): they
      // leave room for the migration's and the sort's copies instead of adding to the peak.
      neighbours_.release_pairs();
      neighbours_.release_candidates();
      timers_.time(t_migrate, [&] {
        if (step >= next_balance_) {
          rebalance();
          next_balance_ = step + kBalanceInterval;
        }
        // Only when the watchdog saw an escaped particle (the rebuild it forced): no collective
        // at the other rebuilds.
        if (state_.rebuild_due) remove_escaped(step);
        halo_->migrate(particles_);
        if (step >= next_sort_) {
          sort_by_cell();
          next_sort_ = step + kSortInterval;
        }
      });
      timers_.time(t_halo, [&] { halo_->build(particles_, ghost_fields_); });
      timers_.time(t_neigh, [&] {
        neighbours_.build(particles_, grid_, resolved_.support + skin_, wall_lists_);
        after_build();
      });
    } else {
      timers_.time(t_halo, [&] { halo_->refresh(particles_, step_fields_); });
    }
    timers_.time(t_select, [&] {
      neighbours_.select(particles_, kernel_, cache_w_, cache_g_, summed_density());
    });
    pairs_ += static_cast<double>(neighbours_.total_pairs());
    track_memory();
  }

  /// Removes the fluid particles that left the domain (watchdog_key() kEscaped: past the
  /// margin, not through a wall (exit_of()), finite and within the speed bound),
  /// at the list rebuild the watchdog's finding forced (LoopState::rebuild_due: the step after
  /// it), before migration: the one point of a step where particles leave. The
  /// decision reads only each particle's own state, so every rank count removes the same
  /// particles on the same step. The removed records are gathered on every rank and booked in
  /// id order (LoopState::removed_budget); the remaining fluid ids are renumbered to stay
  /// 0 .. n - 1 (the rows of the snapshots and checkpoints; order kept, so every order that
  /// breaks ties by id is unchanged); rank 0 reports them (print_removals()). Collective.
  void remove_escaped(std::int64_t step) {
    LoopState& st = state_;
    st.rebuild_due = false;
    particles_.drop_ghosts();
    constexpr int kRecord = 10;  // id, side, mass, heat, x[3], v[3]
    std::vector<double> mine;
    for (std::size_t i = 0; i < particles_.n_local;) {
      if (particles_.kind[i] != Kind::Fluid ||
          static_cast<long long>(watchdog_key(i)) / kIdRange != kEscaped) {
        ++i;
        continue;
      }
      const int side = exit_of(particles_.x[i]).side;
      const auto x3 = to3<D>(particles_.x[i]), v3 = to3<D>(particles_.v[i]);
      mine.insert(mine.end(),
                  {static_cast<double>(particles_.id[i]), static_cast<double>(side),
                   particles_.m[i], particles_.has(Field::Energy) ? particles_.u[i] : 0.0, x3[0],
                   x3[1], x3[2], v3[0], v3[1], v3[2]});
      particles_.erase_local_swap(i);  // i now holds the former last particle
    }
    int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(nranks_)), displs(counts.size());
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
    int total = 0;
    for (int r = 0; r < nranks_; ++r) {
      displs[r] = total;
      total += counts[r];
    }
    if (total == 0) return;
    std::vector<double> all(static_cast<std::size_t>(total));
    MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                   MPI_DOUBLE, comm_);
    const std::size_t n = all.size() / kRecord;
    std::vector<const double*> rec(n);
    for (std::size_t k = 0; k < n; ++k) rec[k] = all.data() + k * kRecord;
    std::sort(rec.begin(), rec.end(), [](const double* a, const double* b) { return a[0] < b[0]; });
    std::vector<std::int64_t> ids(n);
    const Vec<D> g = case_.effects.gravity ? from3<D>(*case_.effects.gravity) : Vec<D>::Zero();
    double mass = 0.0;
    std::array<int, 6> per_side{};
    Diagnostics& b = st.removed_budget;
    for (std::size_t k = 0; k < n; ++k) {
      const double* r = rec[k];
      ids[k] = static_cast<std::int64_t>(r[0]);
      ++per_side[static_cast<std::size_t>(r[1])];
      const double m = r[2];
      Vec<D> x, v;
      for (int j = 0; j < D; ++j) {
        x[j] = r[4 + j];
        v[j] = r[7 + j];
      }
      mass += m;
      b.mass += m;
      for (int j = 0; j < D; ++j) b.momentum[j] += m * v[j];
      b.kinetic += 0.5 * m * v.squaredNorm();
      b.gravity -= m * g.dot(x);
      b.heat += m * r[3];
    }
    for (std::size_t i = 0; i < particles_.n_local; ++i)
      if (particles_.kind[i] == Kind::Fluid)
        particles_.id[i] -=
            std::lower_bound(ids.begin(), ids.end(), particles_.id[i]) - ids.begin();
    st.removed += static_cast<std::int64_t>(n);
    resolved_.n_fluid -= static_cast<std::int64_t>(n);  // the snapshots' and checkpoints' rows
    if (rank_ != 0 || !options_.progress) return;
    RemovalLine& line = removal_line_;
    if (line.count == 0) {
      line.first_step = step;
      line.first_time = st.time;
      const double* r = rec.front();
      line.example = {r[0], r[4], r[5], r[6], std::sqrt(r[7] * r[7] + r[8] * r[8] + r[9] * r[9])};
    }
    line.count += static_cast<std::int64_t>(n);
    line.mass += mass;
    for (std::size_t k = 0; k < per_side.size(); ++k) line.per_side[k] += per_side[k];
    line.step = step;
    line.time = st.time;
    // The first removal at once, then at most one line a second (a splash may shed particles
    // every step), like the progress lines; what is left is printed at the end of the run.
    const double now = MPI_Wtime();
    if (last_removal_line_ < 0 || now - last_removal_line_ >= 1.0) {
      last_removal_line_ = now;
      print_removals();
    }
  }

  /// What print_removals() reports: the removals since the last such line (rank 0).
  struct RemovalLine {
    std::int64_t count = 0, first_step = 0, step = 0;
    double mass = 0.0, first_time = 0.0, time = 0.0;
    std::array<std::int64_t, 6> per_side{};
    std::array<double, 5> example{};  ///< the first one's id, position and speed
  };

  /// One progress line on the removals since the last one (rank 0; nothing if none).
  void print_removals() {
    RemovalLine& line = removal_line_;
    if (line.count == 0) return;
    // "y+ (open)", or "y+ (open): 3, x+ (over its wall): 1" when they left past several sides
    std::string sides;
    const auto n_sides = std::count_if(line.per_side.begin(), line.per_side.end(),
                                       [](std::int64_t c) { return c > 0; });
    for (std::size_t k = 0; k < line.per_side.size(); ++k) {
      if (line.per_side[k] == 0) continue;
      const std::string name =
          fmt::format("{} ({})", kSides[k], case_.walls.sides[k] ? "over its wall" : "open");
      sides += n_sides == 1
                   ? name
                   : fmt::format("{}{}: {}", sides.empty() ? "" : ", ", name, line.per_side[k]);
    }
    const std::string since =
        line.first_step == line.step
            ? std::string()
            : fmt::format(" since step {} (t {:.4f} s)", line.first_step, line.first_time);
    const auto& e = line.example;
    const Diagnostics& b = state_.removed_budget;
    std::printf(
        "  step %8lld  t %.4f s: removed %lld fluid particle%s (%.4g kg)%s that left the domain "
        "past side%s %s, %sid %lld at (%.4g, %.4g, %.4g) m, %.3g m/s; removed so far: %lld, "
        "%.4g kg = %.3g %% of the fluid mass\n",
        static_cast<long long>(line.step), line.time, static_cast<long long>(line.count),
        line.count > 1 ? "s" : "", line.mass, since.c_str(), n_sides > 1 ? "s" : "", sides.c_str(),
        line.count > 1 ? "e.g. " : "", static_cast<long long>(e[0]), e[1], e[2], e[3], e[4],
        static_cast<long long>(state_.removed), b.mass, 100.0 * b.mass / resolved_.fluid_mass);
    std::fflush(stdout);
    line = RemovalLine{};
  }

  /// After a list build, at the build's positions: the counts publish_balance() reports and
  /// which local fluid particles may have a boundary particle among their pairs until the
  /// next build (near_wall_, for wall_gap()): those with one in the 3^D cells around their
  /// cell. A pair within the support now lay within support + skin at the build (by either
  /// criterion the partners moved apart by at most the skin; walls do not move), inside the
  /// cell edge (>= support + skin): the wall then sat in a neighbouring cell. O(particles), on
  /// rebuilds only.
  void after_build() {
    const std::size_t n = particles_.size(), nlocal = particles_.n_local;
    local_fluid_ = 0;
    for (std::size_t i = 0; i < nlocal; ++i) local_fluid_ += particles_.kind[i] == Kind::Fluid;
    wall_ghosts_ = 0;
    for (std::size_t i = nlocal; i < n; ++i) wall_ghosts_ += particles_.kind[i] != Kind::Fluid;
    near_wall_.assign(nlocal, 0);
    if (!case_.walls.any() || n == 0) return;
    // The cells around everything this rank holds (walls and images lie outside the domain).
    const LocalCellBox<D> box(grid_, particles_.x);
    std::vector<char> wall_cell(static_cast<std::size_t>(box.cells()), 0);
    for (std::size_t i = 0; i < n; ++i)
      if (particles_.kind[i] != Kind::Fluid)
        wall_cell[static_cast<std::size_t>(box.key(particles_.x[i]))] = 1;
    const auto stencil = box.stencil();
    for (std::size_t i = 0; i < nlocal; ++i) {
      if (particles_.kind[i] != Kind::Fluid) continue;
      const std::int64_t key = box.key(particles_.x[i]);
      for (const std::int64_t off : stencil)
        if (wall_cell[static_cast<std::size_t>(key + off)]) {
          near_wall_[i] = 1;
          break;
        }
    }
  }

  /// The largest capacities the lists and the particle arrays have held (summary "memory").
  void track_memory() {
    list_bytes_ = std::max(list_bytes_, static_cast<double>(neighbours_.bytes()));
    particle_bytes_ = std::max(particle_bytes_, static_cast<double>(particles_.bytes()));
  }
  /// What the phases read of the lists: walls' lists (none, fluid partners, all) and the
  /// per-pair kernel values (issue 8: memory is spent only on what some phase reads).
  void list_needs() {
    wall_lists_ = WallLists::None;
    for (const auto& phase : phases_) {
      if (phase->wall_neighbours()) {
        const WallLists mine =
            phase->wall_fluid_partners_only() ? WallLists::FluidPartners : WallLists::All;
        wall_lists_ = std::max(wall_lists_, mine);
      }
      cache_w_ = cache_w_ || phase->cached_w();
      cache_g_ = cache_g_ || phase->cached_g();
      sum_density_ = sum_density_ || phase->summed_density();
    }
  }
  /// Where select() sums the density when a phase reads it: the particles' rho.
  std::vector<double>* summed_density() { return sum_density_ ? &particles_.rho : nullptr; }
  // --- end of the neighbour search -----------------------------------------------------------

  void set_up_domain() {
    skin_ = options_.skin * resolved_.support;
    relative_reuse_ = options_.relative_reuse;
    list_needs();
    set_up_grid();
    // First pass: a round-robin share of the seeds gives the decomposition its work counts.
    std::vector<Vec<D>> share;
    std::vector<int> share_work;
    std::int64_t k = 0;
    generate_scene(case_, [&](const SeedParticle& s) {
      if (k++ % nranks_ != rank_) return;
      share.push_back(from3<D>(s.x));
      share_work.push_back(work_of(s.kind));
    });
    decomposition_ = decompose(share, share_work);
    std::vector<Vec<D>>().swap(share);
    std::vector<int>().swap(share_work);
    // Second pass: count what this rank owns, so that its arrays take their exact size (no
    // growth by doubling); third pass: keep it.
    std::size_t owned = 0;
    generate_scene(case_, [&](const SeedParticle& s) {
      Vec<D> x = from3<D>(s.x);
      grid_.wrap(x);
      if (decomposition_.owner(grid_.owning_cell(x)) == rank_) ++owned;
    });
    particles_.enable(particle_fields_);
    particles_.reserve(owned);
    generate_scene(case_, [&](const SeedParticle& s) {
      Vec<D> x = from3<D>(s.x);
      grid_.wrap(x);
      if (decomposition_.owner(grid_.owning_cell(x)) != rank_) return;
      const std::size_t i = particles_.push_back(x, from3<D>(s.v), s.mass, s.id, s.kind);
      if (particles_.has(Field::Density)) particles_.rho[i] = s.density;
      if (particles_.has(Field::Pressure))
        particles_.p[i] = s.pressure;  // gas: sets u in prepare()
    });
    particles_.n_local = particles_.size();
    halo_ = std::make_unique<Halo<D>>(comm_, grid_, decomposition_);
    if (case_.walls.any() && !walls_cover_support(case_)) set_wall_masses();
    recut_at_measured_work();
  }

  // --- decomposition (slabs or METIS, case key `decomposition`) ------------------------------

  /// The work of one particle for the decomposition before any list is built (the scene's
  /// set-up and a restart), by kind: a fluid particle runs every phase over its neighbours
  /// (walls included); a wall particle costs its own list only when some phase reads wall
  /// lists, and otherwise little more than its place in the cells and the halo. Replaced by
  /// measured_work() as soon as lists exist.
  int work_of(Kind kind) const {
    if (kind == Kind::Fluid) return kFluidWork;
    return wall_lists_ != WallLists::None ? kWallListWork : kWallWork;
  }
  /// The work of the first `n` of `kinds` (all of them by default).
  std::vector<int> work_of(const std::vector<Kind>& kinds,
                           std::size_t n = std::numeric_limits<std::size_t>::max()) const {
    std::vector<int> work(std::min(n, kinds.size()));
    for (std::size_t i = 0; i < work.size(); ++i) work[i] = work_of(kinds[i]);
    return work;
  }
  static constexpr int kFluidWork = 8, kWallListWork = 4, kWallWork = 1;

  /// The work of every local particle from the pairs of the lists' last selection (aligned
  /// with the locals: no particle joins, leaves or moves in storage between two rebuilds), in
  /// units of a wall pair visit: a fluid pair counts 2 (every phase loops over a fluid
  /// particle's pairs; the walls' own lists are read by one loop, the wall pressure of PCISPH
  /// and DFSPH), a fluid particle 8 besides (its per-particle work: equation of state,
  /// integration, diagnostics), a wall 1 (cells, halo, the loops that skip it) plus its pairs
  /// if it has a list. Calibrated on the 3D dam break's 2-rank runs against each rank's busy
  /// CPU (docs/scaling.md, "3D dam break, 1 -> 2 ranks"): a listed wall counted 8 like a
  /// fluid particle left PCISPH 1.08-1.10 and DFSPH 1.04-1.06 busy max/mean, the wall-heavy
  /// slab short of fluid (most walls have no fluid partner and cost next to nothing); 1 brings
  /// both to 1.00-1.03 (a wall pair of 2 was no better). Falls back to work_of() without lists.
  std::vector<int> measured_work() const {
    const std::size_t n = particles_.n_local;
    if (neighbours_.size() != n) return work_of(particles_.kind, n);
    std::vector<int> work(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto pairs = static_cast<int>(neighbours_.count(i));  // 0 for a wall without a list
      work[i] = particles_.kind[i] == Kind::Fluid ? kListWork + 2 * pairs : kWallWork + pairs;
    }
    return work;
  }
  static constexpr int kListWork = 8;

  /// The cell -> rank map the case asks for, from the work of `positions` (this rank's share,
  /// `work` aligned with it; the sums are reduced over ranks inside). Collective.
  Decomposition decompose(const std::vector<Vec<D>>& positions,
                          const std::vector<int>& work) const {
    if (case_.decomposition.type == DecompositionSpec::Type::Metis)
      return metis_decomposition<D>(comm_, grid_, positions, work);
    return slab_decomposition<D>(comm_, grid_, positions, work, longest_axis(grid_));
  }

  /// Whether the most loaded rank holds more than decomposition.imbalance times the mean of
  /// `work` (this rank's share). Collective.
  bool unbalanced(const std::vector<int>& work) const {
    long long most = 0;
    for (int w : work) most += w;
    long long total = most;
    MPI_Allreduce(MPI_IN_PLACE, &most, 1, MPI_LONG_LONG, MPI_MAX, comm_);
    MPI_Allreduce(MPI_IN_PLACE, &total, 1, MPI_LONG_LONG, MPI_SUM, comm_);
    return static_cast<double>(most) >
           case_.decomposition.imbalance * static_cast<double>(total) / nranks_;
  }

  /// The set-up's decomposition (by kind) re-cut at the work measured on it: ghosts and
  /// candidate lists are built once on the scene as placed, each particle's work read from its
  /// pairs (measured_work()), and the cells re-assigned by it. Set-up only (before the first
  /// step, which builds its own lists); results do not depend on it.
  void recut_at_measured_work() {
    if (nranks_ == 1) return;
    halo_->build(particles_, {});
    neighbours_.build(particles_, grid_, resolved_.support + skin_, wall_lists_);
    neighbours_.select(particles_, kernel_, false, false);
    particles_.drop_ghosts();
    decomposition_ = decompose(particles_.x, measured_work());
    halo_ = std::make_unique<Halo<D>>(comm_, grid_, decomposition_);
    halo_->migrate(particles_);
    halo_ = std::make_unique<Halo<D>>(comm_, grid_, decomposition_);  // its traffic: the steps'
  }

  /// The cell grid of the set-up and of a restart: cells as wide as the candidate radius (all
  /// candidates lie in the 3^D stencil), reaching a domain length beyond the watchdog's margin
  /// (a particle still in the run lies within the margin plus two steps' travel): one thrown
  /// farther in one step counts in the outermost cell of that reach until the watchdog stops
  /// the run at the end of the step, instead of widening the neighbour search's cell box
  /// (CellGrid::reach_coord(); it once failed a diverging run with "more than 2^32 - 2 cells").
  void set_up_grid() {
    grid_ = CellGrid<D>(from3<D>(case_.domain.lo), from3<D>(case_.domain.hi),
                        resolved_.support + skin_, case_.periodic);
    Vec<D> reach;
    for (int k = 0; k < D; ++k) reach[k] = watch_margin_[k] + grid_.length(k);
    grid_.set_reach(reach);
    reuse_.reset();
    if (relative_reuse_ && skin_ > 0) {
      std::array<int, D> margin;
      for (int k = 0; k < D; ++k)
        margin[k] = static_cast<int>(std::ceil(watch_margin_[k] / grid_.edge(k))) + 1;
      reuse_ = std::make_unique<RelativeListReuse<D>>(grid_, margin);
    }
  }

  /// Re-partitions (slabs re-cut at the current quantiles of the work, or METIS on the current
  /// work per cell) when the most loaded rank holds more than decomposition.imbalance times the
  /// mean work (the flow moves particles between subdomains). The work is measured on the
  /// lists of the last steps (measured_work()). Results do not change, only who computes them.
  void rebalance() {
    if (nranks_ == 1) return;
    const std::vector<int> work = measured_work();
    if (!unbalanced(work)) return;
    particles_.drop_ghosts();
    decomposition_ = decompose(particles_.x, work);
    comm_before_.seconds += halo_->stats().seconds;
    comm_before_.bytes_sent += halo_->stats().bytes_sent;
    halo_ = std::make_unique<Halo<D>>(comm_, grid_, decomposition_);
    ++rebalances_;
  }

  /// Balance and halo volume of this step, as run counters (summary.json "counters"): the
  /// particles of the most loaded rank ("rank_particles_max"; the mean is n / ranks), its
  /// fluid particles ("rank_fluid_max"), the pairs of this step ("pairs", summed over ranks;
  /// "rank_pairs_max") and the ghost copies made by the halo ("ghosts", summed over ranks;
  /// "rank_ghosts_max"; "wall_ghosts": those of boundary particles, summed).
  void publish_balance(PhaseCounters& counters) const {
    const double pairs = static_cast<double>(neighbours_.total_pairs());
    counters.sum["pairs"] = pairs;
    if (nranks_ == 1) return;
    counters.max["rank_pairs_max"] = pairs;
    counters.max["rank_particles_max"] = static_cast<double>(particles_.n_local);
    counters.max["rank_fluid_max"] = static_cast<double>(local_fluid_);
    const double ghosts = static_cast<double>(particles_.size() - particles_.n_local);
    counters.sum["ghosts"] = ghosts;
    counters.sum["wall_ghosts"] = static_cast<double>(wall_ghosts_);
    counters.max["rank_ghosts_max"] = ghosts;
  }

  // --- end of decomposition ------------------------------------------------------------------

  /// Reorders the local particles by cell (then id) so that neighbours sit close in memory.
  /// Results do not depend on storage order, only speed does.
  void sort_by_cell() {
    const std::size_t n = particles_.n_local;
    std::vector<std::int64_t> cell(n);
    for (std::size_t i = 0; i < n; ++i) cell[i] = grid_.owning_cell(particles_.x[i]);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      if (cell[a] != cell[b]) return cell[a] < cell[b];
      if (particles_.kind[a] != particles_.kind[b]) return particles_.kind[a] < particles_.kind[b];
      return particles_.id[a] < particles_.id[b];
    });
    particles_.permute_locals(order);
  }

  /// Akinci et al. (2012): a boundary particle's volume is 1 / sum_k W_bk over boundary
  /// neighbours (itself included), its mass rho0 times that volume.
  void set_wall_masses() {
    halo_->build(particles_, {});
    neighbours_.build(particles_, grid_, kernel_);
    const double w0 = kernel_.W(0.0);
    for (std::size_t i = 0; i < particles_.n_local; ++i) {
      if (particles_.kind[i] != Kind::Wall) continue;
      double sum = w0;  // the volume needs only positions: masses can change in place
      neighbours_.for_each(i, [&](std::uint32_t j, std::size_t k) {
        if (particles_.kind[j] == Kind::Wall) sum += neighbours_.w(k);
      });
      particles_.m[i] = case_.material.rho0 / sum;
    }
    particles_.drop_ghosts();
  }

  /// Fixed dt, or the CFL limit from the sound speed, the fastest particle and the largest
  /// acceleration (Monaghan 1992's force criterion), from the step's maxima over all ranks
  /// (step_maxima()): the same on every rank.
  double time_step(const StepMaxima& m) const {
    if (case_.time.dt) return *case_.time.dt;
    return adaptive_step(m).dt;
  }

  /// The step the adaptive rule takes (what time_step() gives without time.dt), and what set
  /// it, for the message of check_fixed_step().
  struct AdaptiveStep {
    double dt = 0.0;
    std::string by;
  };
  AdaptiveStep adaptive_step(const StepMaxima& m) const {
    if (std::isfinite(m.limit)) {
      if (m.limit >= resolved_.dt_max) return {resolved_.dt_max, "the method's dt_max"};
      // The phase whose limit it is (DFSPH's is the same on every rank; a gas phase's too).
      std::string name = "a phase";
      for (const auto& phase : phases_)
        if (phase->time_step_limit() <= m.limit) name = "phase " + phase->name();
      return {m.limit, "the step limit of " + name +
                           " (docs/method.md, \"A fixed step and the "
                           "wall force\")"};
    }
    const double h = resolved_.smoothing;
    AdaptiveStep s{resolved_.dt_max, "the method's dt_max"};
    const double by_speed = case_.time.cfl * h / (resolved_.c0 + m.v);
    if (by_speed < s.dt) s = {by_speed, "the CFL estimate on the fastest particle"};
    const double by_force = m.a > 0 ? case_.time.cfl * std::sqrt(h / m.a) : s.dt;
    if (by_force < s.dt) s = {by_force, "the force criterion on the largest acceleration"};
    return s;
  }

  /// With a fixed time.dt: every step, time.dt over the step the adaptive rule would take now
  /// (counter fixed_dt_ratio) and whether it is longer (fixed_dt_steps_over, whose total counts
  /// those steps); the first such step prints one warning. A fixed step overrides the CFL
  /// estimate, the force criterion and the phases' limits (the stability map: with walls,
  /// fixed steps above 1-2 times the CFL step at rest diverge; docs/method.md, "A fixed step
  /// and the wall force"). Nothing without time.dt.
  void check_fixed_step(const StepMaxima& m, std::int64_t step, double time,
                        PhaseCounters& counters) {
    if (!case_.time.dt) return;
    const AdaptiveStep a = adaptive_step(m);
    const double ratio = a.dt > 0.0 ? *case_.time.dt / a.dt : 0.0;
    counters.max["fixed_dt_ratio"] = ratio;
    counters.max["fixed_dt_steps_over"] = ratio > 1.0 ? 1.0 : 0.0;
    if (ratio > 1.0 && !warned_fixed_step_ && rank_ == 0)
      std::fprintf(stderr,
                   "warning: step %lld, t = %.6g s: the fixed time.dt = %.4g s is %.3g times the "
                   "step the adaptive rule would take now (%.4g s, set by %s); a fixed step "
                   "overrides that limit and the run may diverge: leave time.dt unset or lower "
                   "it (summary: fixed_dt_steps_over counts such steps)\n",
                   static_cast<long long>(step), time, *case_.time.dt, ratio, a.dt, a.by.c_str());
    if (ratio > 1.0) warned_fixed_step_ = true;
  }

  /// Semi-implicit (symplectic) Euler for the fluid; boundary particles stay where they are.
  void integrate(double dt) {
    const bool energy = particles_.has(Field::EnergyRate);
    const bool keep_acceleration = particles_.has(Field::AccelPrev);  // Newmark's a_n
    for (std::size_t i = 0; i < particles_.n_local; ++i) {
      if (particles_.kind[i] != Kind::Fluid) continue;
      if (keep_acceleration) particles_.a_prev[i] = particles_.a[i];
      particles_.v[i] += dt * particles_.a[i];
      particles_.x[i] += dt * particles_.v[i];
      if (energy) particles_.u[i] += dt * particles_.du[i];
    }
  }

  void write_output(double time, std::int64_t step) {
    // The columns come from the one output table (hybridsph/io/fields.hpp).
    const auto groups =
        snapshot_groups(particles_, case_.output.fields, resolved_.n_fluid,
                        case_.walls.any() ? std::optional(resolved_.n_wall) : std::nullopt);
    SnapshotInfo info{static_cast<int>(snapshots_.size()), time, step, D,
                      run_attributes(case_, resolved_)};
    info.fluid_count = resolved_.n_fluid;  // series.xmf: each snapshot's rows (removals)
    write_snapshot(comm_, options_.output_dir, info, groups);
    snapshots_.push_back(info);
    if (rank_ == 0) write_series(options_.output_dir, snapshots_, groups);
  }

  void print_header() const {
    if (rank_ != 0) return;
    std::printf("hybridsph %s: %s, %dD, method %s, %d rank%s (%s)\n", HYBRIDSPH_VERSION,
                case_.name.c_str(), D, case_.method.type.c_str(), nranks_, nranks_ > 1 ? "s" : "",
                decomposition_.description().c_str());
    std::printf(
        "  particles: %lld fluid, %lld wall; support %.4g m, ~%.0f neighbours; c0 %.4g "
        "m/s; dt %s%.3g s\n",
        static_cast<long long>(resolved_.n_fluid), static_cast<long long>(resolved_.n_wall),
        resolved_.support, resolved_.expected_neighbours, resolved_.c0, resolved_.cfl ? "~" : "",
        resolved_.dt);
    for (const auto& cut : resolved_.obstacle_cuts) std::printf("  %s\n", describe(cut).c_str());
    std::printf("  phases:");
    for (const auto& phase : phases_) std::printf(" %s", phase->name().c_str());
    std::printf("\n  output: %s\n", options_.output_dir.string().c_str());
    std::fflush(stdout);
  }

  /// `elapsed`: this job's wall time; its rate and ETA are those of the steps since its start
  /// (job_start_step_, job_start_time_), which a restart does not take at t = 0.
  void print_progress(std::int64_t step, double time, double dt, double elapsed) const {
    const double t_end = case_.time.end;
    const double done = time - job_start_time_;
    const double eta = done > 0 ? elapsed * (t_end - time) / done : 0.0;
    const double rate = static_cast<double>(resolved_.n_fluid + resolved_.n_wall) *
                        static_cast<double>(step - job_start_step_) / elapsed;
    std::printf("  step %8lld  t %.4f / %.4f s  dt %.3e  ETA %6.1f s  %.3g particle-steps/s\n",
                static_cast<long long>(step), time, t_end, dt, eta, rate);
    std::fflush(stdout);
  }

  RunReport make_report(std::int64_t steps, double time, double wall, const Diagnostics& first,
                        double max_density_error) const {
    RunReport r;
    r.case_name = case_.name;
    r.method = case_.method.type;
    r.dimension = D;
    r.ranks = nranks_;
    r.steps = steps;
    r.time = time;
    r.restarted = !options_.restart.empty();
    r.start_step = job_start_step_;
    r.start_time = job_start_time_;
    r.wall_seconds = wall;
    r.n_fluid = resolved_.n_fluid;  // at the end: removed fluid is not counted
    r.n_fluid_removed = state_.removed;
    r.removed = state_.removed_budget;
    r.n_wall = resolved_.n_wall;
    r.particle_steps_per_second =
        wall > 0 ? static_cast<double>(resolved_.n_fluid + state_.removed + resolved_.n_wall) *
                       static_cast<double>(steps - job_start_step_) / wall
                 : 0;
    r.decomposition = decomposition_.description();
    for (const auto& phase : phases_) r.phases.push_back(phase->name());
    r.timer_names = timers_.names();
    r.timer_seconds = timers_.seconds();
    r.timer_cpu = timers_.cpu_seconds();
    r.comm_seconds = comm_before_.seconds + halo_->stats().seconds;
    r.bytes_sent = static_cast<double>(comm_before_.bytes_sent + halo_->stats().bytes_sent);
    if (rebalances_ > 0)
      r.decomposition += ", re-cut " + std::to_string(rebalances_) + " time" +
                         (rebalances_ > 1 ? "s" : "") + " to balance";
    r.counters = counters_.series();
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    r.peak_rss = 1024.0 * static_cast<double>(usage.ru_maxrss);  // kB on Linux
    r.list_bytes = list_bytes_;
    r.particle_bytes = particle_bytes_;
    r.first = first;
    r.last = state_.last;
    r.max_density_error = max_density_error;
    r.min_wall_distance = state_.min_wall_distance;
    r.min_wall_particle_distance = state_.min_wall_particle_distance;
    r.min_wall_time = state_.min_wall_time;
    r.max_energy_rise = state_.max_energy_rise;
    r.max_energy_rise_time = state_.max_energy_rise_time;
    r.max_speed = state_.max_speed;
    r.max_speed_time = state_.max_speed_time;
    r.snapshots = static_cast<int>(snapshots_.size());
    r.resolved = resolved_;
    return r;
  }

  MPI_Comm comm_;
  int rank_ = 0, nranks_ = 1;
  Case case_;
  RunOptions options_;
  Resolved resolved_;
  SmoothingKernel<D> kernel_;
  PhaseList<D> phases_;
  FieldSet ghost_fields_, particle_fields_;
  FieldSet step_fields_;  ///< what the refresh at a step's start sends (step_start_fields())
  CellGrid<D> grid_;
  Decomposition decomposition_;
  std::unique_ptr<Halo<D>> halo_;
  CommStats comm_before_;  ///< traffic of the halos replaced by rebalance()
  int rebalances_ = 0;
  Particles<D> particles_;
  NeighbourList<D> neighbours_;
  Timers timers_;
  std::vector<SnapshotInfo> snapshots_;
  LoopState state_;
  std::string status_ = "completed", status_reason_;  ///< "diverged": the watchdog stopped it
  Vec<D> watch_margin_ = Vec<D>::Zero();  ///< watchdog: how far outside the domain, per axis
  std::array<std::array<double, 2>, D> walls_extent_{};  ///< walls_extent() per axis
  RemovalLine removal_line_;       ///< removals not reported yet (rank 0, print_removals())
  double last_removal_line_ = -1;  ///< wall time of the last such line (-1: none yet)
  StepCounters counters_;
  double pairs_ = 0.0;
  double list_bytes_ = 0.0, particle_bytes_ = 0.0;  ///< peaks (track_memory())
  // Neighbour search (issue 8).
  double skin_ = 0.0;  ///< Verlet skin [m]
  /// Lists kept by the relative criterion too (RunOptions::relative_reuse, or the
  /// checkpoint's), its state, and whether it kept this step's lists.
  bool relative_reuse_ = true;
  std::unique_ptr<RelativeListReuse<D>> reuse_;
  bool kept_relative_ = false;
  WallLists wall_lists_ = WallLists::None;
  bool cache_w_ = false, cache_g_ = false, sum_density_ = false;
  bool rebuilt_ = false;
  bool warned_fixed_step_ = false;  ///< check_fixed_step() has printed its warning
  std::vector<char> near_wall_;  ///< per local fluid particle: a wall may be a pair (after_build)
  std::size_t local_fluid_ = 0, wall_ghosts_ = 0;  ///< at the last build (publish_balance)
  std::int64_t next_balance_ = kBalanceInterval, next_sort_ = 0;
  std::vector<Vec<D>> restart_build_;        ///< a restart's list build positions (first step only)
  std::int64_t restart_step_ = -1;           ///< a restart's first step (Verlet lists), else -1
  std::int64_t job_start_step_ = 0;          ///< the step this job started at (run())
  double job_start_time_ = 0.0;              ///< and its time
  std::string case_yaml_;                    ///< the case as given: stored in checkpoints
  std::vector<std::string> case_overrides_;  ///< its --set overrides
  io::RunIdentity identity_;  ///< the run's id and case hash: in the marker and checkpoints
};

}  // namespace

double memory_bound_per_rank(MPI_Comm comm, const RunOptions& options) {
  if (options.max_memory_per_rank > 0) return options.max_memory_per_rank;
  MPI_Comm node;
  MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int on_node = 1;
  MPI_Comm_size(node, &on_node);
  MPI_Comm_free(&node);
  const double physical =
      static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  // The same bound on every rank (nodes may differ): the smallest.
  double bound = physical / on_node;
  MPI_Allreduce(MPI_IN_PLACE, &bound, 1, MPI_DOUBLE, MPI_MIN, comm);
  return bound;
}

void check_memory(const Case& c, int ranks, double bound) {
  const MemoryEstimate m = estimate_memory(c, ranks);
  if (m.per_rank <= bound) return;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "the scene holds about %.3g particles (fluid and wall) and a grid of %.3g cells: "
                "about %.3g GB per rank on %d rank%s (%.0f bytes per particle, %.0f per cell on "
                "every rank), above the bound of %.3g GB per rank",
                m.particles, m.cells, m.per_rank / 1e9, ranks, ranks > 1 ? "s" : "", m.per_particle,
                kBytesPerCell, bound / 1e9);
  throw c.error("resolution.dx", buf,
                "a scene that fits: a larger dx, more ranks or --max-memory GB per rank");
}

Case restart_case(const std::filesystem::path& checkpoint, std::vector<std::string>* overrides) {
  std::map<std::string, SnapshotAttribute::Value> attributes;
  try {
    attributes = read_checkpoint_attributes(checkpoint);
  } catch (const std::exception& e) {
    throw CaseError("--restart", 0, std::string("error: --restart ") + e.what());
  }
  auto text = [&](const char* key) {
    const auto it = attributes.find(key);
    if (it == attributes.end() || !std::holds_alternative<std::string>(it->second))
      throw CaseError("--restart", 0,
                      fmt::format("error: --restart {}: the checkpoint lacks its attribute {}",
                                  checkpoint.string(), key));
    return std::get<std::string>(it->second);
  };
  const std::string yaml = text("checkpoint.case_yaml");
  if (yaml.empty())
    throw CaseError(
        "--restart", 0,
        fmt::format("error: --restart {}: the checkpoint holds no case text", checkpoint.string()));
  std::vector<std::string> sets;
  try {
    sets = json_texts(nlohmann::json::parse(text("checkpoint.case_overrides")));
  } catch (const nlohmann::json::exception&) {
    throw CaseError(
        "--restart", 0,
        fmt::format("error: --restart {}: its case overrides cannot be read", checkpoint.string()));
  }
  if (overrides) *overrides = sets;
  return parse_case_text(yaml, text("checkpoint.case_source"), sets);
}

int run_case(MPI_Comm comm, const Case& c, const RunOptions& options) {
  // Arrays from 256 KiB up get their own pages (glibc's default raises this threshold to the
  // largest block freed so far, up to 32 MB, after which the lists' and the snapshots' large
  // arrays come from the heap and their freed room is not returned: measured 81 MB against
  // 68 MB peak resident set on the 3D dam break, docs/benchmarks.md). Speed is unaffected: the
  // large arrays are allocated on list builds and snapshots only.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  check_memory(c, ranks, memory_bound_per_rank(comm, options));
  switch (c.dimension) {
    case 1:
      return Simulation<1>(comm, c, options).run();
    case 2:
      return Simulation<2>(comm, c, options).run();
    case 3:
      return Simulation<3>(comm, c, options).run();
  }
  throw CaseError("dimension", 0, "error: dimension: expected 1, 2 or 3");
}

}  // namespace hybridsph
