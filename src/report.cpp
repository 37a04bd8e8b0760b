#include "hybridsph/report.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace hybridsph {

namespace {

double relative_drift(double now, double then, double scale) {
  return scale > 0 ? (now - then) / scale : 0.0;
}

}  // namespace

void StepCounters::add(MPI_Comm comm, const PhaseCounters& step) {
  if (step.sum.empty() && step.max.empty()) return;
  std::vector<double> sums, maxes;
  for (const auto& [name, value] : step.sum) sums.push_back(value);
  for (const auto& [name, value] : step.max) maxes.push_back(value);
  MPI_Allreduce(MPI_IN_PLACE, sums.data(), static_cast<int>(sums.size()), MPI_DOUBLE, MPI_SUM,
                comm);
  MPI_Allreduce(MPI_IN_PLACE, maxes.data(), static_cast<int>(maxes.size()), MPI_DOUBLE, MPI_MAX,
                comm);
  add_reduced(step, sums, maxes);
}

void StepCounters::add_reduced(const PhaseCounters& step, const std::vector<double>& sums,
                               const std::vector<double>& maxes) {
  if (step.sum.empty() && step.max.empty()) return;
  auto record = [&](const std::string& name, double value) {
    Series& s = series_[name];
    s.total += value;
    s.max = s.steps ? std::max(s.max, value) : value;
    ++s.steps;
  };
  std::size_t k = 0;
  for (const auto& entry : step.sum) record(entry.first, sums[k++]);
  k = 0;
  for (const auto& entry : step.max) record(entry.first, maxes[k++]);
}

void write_summary(MPI_Comm comm, const std::filesystem::path& path, RunReport& r) {
  int nranks = 1, rank = 0;
  MPI_Comm_size(comm, &nranks);
  MPI_Comm_rank(comm, &rank);
  const int n = static_cast<int>(r.timer_seconds.size());
  r.timer_max.assign(static_cast<std::size_t>(n), 0.0);
  r.timer_mean.assign(static_cast<std::size_t>(n), 0.0);
  MPI_Allreduce(r.timer_seconds.data(), r.timer_max.data(), n, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(r.timer_seconds.data(), r.timer_mean.data(), n, MPI_DOUBLE, MPI_SUM, comm);
  for (double& t : r.timer_mean) t /= nranks;
  r.timer_cpu.resize(static_cast<std::size_t>(n), 0.0);
  r.timer_cpu_max.assign(static_cast<std::size_t>(n), 0.0);
  r.timer_cpu_mean.assign(static_cast<std::size_t>(n), 0.0);
  MPI_Allreduce(r.timer_cpu.data(), r.timer_cpu_max.data(), n, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(r.timer_cpu.data(), r.timer_cpu_mean.data(), n, MPI_DOUBLE, MPI_SUM, comm);
  for (double& t : r.timer_cpu_mean) t /= nranks;
  // Communication share: time in migration, halo build and refresh over the wall time.
  double comm_max = r.comm_seconds, bytes = r.bytes_sent;
  MPI_Allreduce(MPI_IN_PLACE, &comm_max, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(MPI_IN_PLACE, &bytes, 1, MPI_DOUBLE, MPI_SUM, comm);
  r.bytes_sent = bytes;
  {
    std::array<double, 4> mem{r.peak_rss, r.list_bytes, r.particle_bytes, r.peak_rss};
    std::array<double, 4> mx{};
    MPI_Allreduce(mem.data(), mx.data(), 3, MPI_DOUBLE, MPI_MAX, comm);
    MPI_Allreduce(&mem[3], &r.peak_rss_total, 1, MPI_DOUBLE, MPI_SUM, comm);
    r.peak_rss_max = mx[0];
    r.list_bytes_max = mx[1];
    r.particle_bytes_max = mx[2];
  }
  r.comm_share = r.wall_seconds > 0 ? comm_max / r.wall_seconds : 0.0;
  // Load imbalance: max over mean of each rank's work — neighbour search and phases, i.e.
  // every section but communication, the reductions of integrate and diagnostics, and output.
  double compute = 0.0;
  for (std::size_t k = 0; k < r.timer_names.size(); ++k) {
    const std::string& name = r.timer_names[k];
    if (name != "migrate" && name != "halo" && name != "halo-refresh" && name != "integrate" &&
        name != "diagnostics" && name != "output")
      compute += r.timer_seconds[k];
  }
  double cmax = compute, csum = compute;
  MPI_Allreduce(MPI_IN_PLACE, &cmax, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(MPI_IN_PLACE, &csum, 1, MPI_DOUBLE, MPI_SUM, comm);
  r.load_imbalance = csum > 0 ? cmax / (csum / nranks) : 1.0;
  if (rank != 0) return;

  const Diagnostics& a = r.first;
  const Diagnostics& b = r.last;
  const double e_scale = std::max({std::abs(a.total()), std::abs(b.kinetic), 1e-300});
  // Momentum drift relative to mass times a reference speed (the sound speed for a gas).
  const double v_scale = std::max(r.resolved.v_ref, r.resolved.c0);
  const double p_scale = v_scale > 0 ? a.mass * v_scale : 1.0;
  // Drifts of the budget that includes the fluid removed outside the domain (as it was when
  // removed): what the method conserves.
  const Diagnostics& out = r.removed;
  double dp = 0.0;
  for (int k = 0; k < 3; ++k) dp += std::pow(b.momentum[k] + out.momentum[k] - a.momentum[k], 2);

  // Keys in the order written (ordered_json); numbers that are not finite become null.
  using Json = nlohmann::ordered_json;
  Json j;
  j["case"] = r.case_name;
  j["method"] = r.method;
  j["status"] = r.status;
  if (!r.status_reason.empty()) j["status_reason"] = r.status_reason;
  j["dimension"] = r.dimension;
  j["ranks"] = r.ranks;
  j["decomposition"] = r.decomposition;
  j["particles"] = {{"fluid", r.n_fluid}, {"wall", r.n_wall}};
  // The scene as built: the fluid each obstacle took from each fluid block it overlaps.
  Json cuts = Json::array();
  for (const auto& cut : r.resolved.obstacle_cuts)
    cuts.push_back({{"obstacle", cut.obstacle},
                    {"fluid_block", cut.block},
                    {"removed", cut.removed},
                    {"of", cut.sites},
                    {"share", cut.share()}});
  j["scene"] = {{"fluid_removed_by_obstacles", cuts}};
  // Fluid removed outside the domain (docs/running.md, "Fluid that leaves the domain is removed");
  // particles.fluid counts the rest.
  j["removed"] = {{"fluid", r.n_fluid_removed},
                  {"mass", out.mass},
                  {"mass_share", a.mass > 0 ? out.mass / a.mass : 0.0},
                  {"energy", out.total()}};
  j["steps"] = r.steps;
  j["time"] = r.time;
  // wall_seconds and particle_steps_per_second are this job's; a restart says where it began.
  if (r.restarted) j["restarted_from"] = {{"step", r.start_step}, {"time", r.start_time}};
  j["wall_seconds"] = r.wall_seconds;
  j["particle_steps_per_second"] = r.particle_steps_per_second;
  j["snapshots"] = r.snapshots;
  j["phases"] = r.phases;
  j["timers"] = Json::object();
  for (std::size_t k = 0; k < r.timer_names.size(); ++k)
    j["timers"][r.timer_names[k]] = {{"max", r.timer_max[k]},
                                     {"mean", r.timer_mean[k]},
                                     {"cpu_max", r.timer_cpu_max[k]},
                                     {"cpu_mean", r.timer_cpu_mean[k]}};
  j["counters"] = Json::object();
  for (const auto& [name, c] : r.counters)
    j["counters"][name] = {{"mean", c.mean()}, {"max", c.max}, {"total", c.total}};
  j["communication_share"] = r.comm_share;
  j["bytes_sent"] = r.bytes_sent;
  j["load_imbalance"] = r.load_imbalance;
  // Peak resident set of all ranks together over the particles (fluid and wall): the figure
  // issue 8 bounds (docs/benchmarks.md); the lists' and particles' peaks of the busiest rank.
  const double n_particles = static_cast<double>(r.n_fluid + r.n_fluid_removed + r.n_wall);
  j["memory"] = {
      {"peak_rss_bytes_total", r.peak_rss_total},
      {"peak_rss_bytes_max_rank", r.peak_rss_max},
      {"peak_rss_bytes_per_particle", n_particles > 0 ? r.peak_rss_total / n_particles : 0.0},
      {"neighbour_list_bytes_max_rank", r.list_bytes_max},
      {"particle_array_bytes_max_rank", r.particle_bytes_max}};
  j["max_density_error"] = r.max_density_error;
  j["max_speed"] = {{"speed", r.max_speed},
                    {"time", r.max_speed_time},
                    {"v_ref", r.resolved.v_ref},
                    {"bound", r.resolved.speed_bound}};
  j["final_density_error"] = b.max_density_error;
  if (r.n_wall > 0)  // docs/method.md, "Walls": every step's minimum over the fluid, in dx
    j["walls"] = {{"min_wall_distance", r.min_wall_distance},
                  {"min_wall_distance_time", r.min_wall_time},
                  {"min_wall_particle_distance", r.min_wall_particle_distance}};
  j["energy"] = {{"kinetic", b.kinetic},
                 {"gravity", b.gravity},
                 {"potential", b.potential},
                 {"heat", b.heat},
                 {"total", b.total()},
                 {"removed", out.total()},
                 {"initial_total", a.total()},
                 {"max_rise", r.max_energy_rise},
                 {"max_rise_time", r.max_energy_rise_time}};
  j["drift"] = {{"mass", relative_drift(b.mass + out.mass, a.mass, a.mass)},
                {"momentum", std::sqrt(dp) / p_scale},
                {"energy", relative_drift(b.total() + out.total(), a.total(), e_scale)}};
  j["resolved"] = {
      {"support", r.resolved.support}, {"expected_neighbours", r.resolved.expected_neighbours},
      {"c0", r.resolved.c0},           {"v_ref", r.resolved.v_ref},
      {"dt", r.resolved.dt},           {"cfl", r.resolved.cfl}};

  // Written to a temporary name and renamed, and checked: a full disk is an error, not a
  // summary that silently lacks its end.
  const std::string tmp = path.string() + ".tmp";
  std::ofstream f(tmp);
  f << j.dump(2) << "\n";
  f.close();
  std::error_code ec;
  if (!f) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + " (disk full or not writable)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
}

void print_report(std::FILE* out, const RunReport& r) {
  const std::string restarted = r.restarted
                                    ? fmt::format(" ({} of them in this job, from t = {:.4g} s)",
                                                  r.steps - r.start_step, r.start_time)
                                    : "";
  fmt::print(out,
             "\nsummary: {} steps to t = {:.4g} s{} in {:.2f} s wall, {:.3g} particle-steps/s\n",
             r.steps, r.time, restarted, r.wall_seconds, r.particle_steps_per_second);
  fmt::print(out, "  {:<24} {:>10} {:>10} {:>7}\n", "section", "max [s]", "mean [s]", "share");
  for (std::size_t k = 0; k < r.timer_names.size(); ++k)
    fmt::print(out, "  {:<24} {:10.3f} {:10.3f} {:6.1f}%\n", r.timer_names[k], r.timer_max[k],
               r.timer_mean[k], r.wall_seconds > 0 ? 100.0 * r.timer_max[k] / r.wall_seconds : 0.0);
  fmt::print(out, "  communication {:.1f}% of wall time, load imbalance {:.3f} (max/mean)\n",
             100.0 * r.comm_share, r.load_imbalance);
  const double n_particles = static_cast<double>(r.n_fluid + r.n_fluid_removed + r.n_wall);
  fmt::print(out,
             "  peak memory {:.1f} MB over all ranks ({:.0f} bytes per particle); busiest rank: "
             "neighbour lists {:.1f} MB, particle arrays {:.1f} MB\n",
             r.peak_rss_total / 1e6, n_particles > 0 ? r.peak_rss_total / n_particles : 0.0,
             r.list_bytes_max / 1e6, r.particle_bytes_max / 1e6);
  for (const auto& [name, c] : r.counters)
    fmt::print(out, "  {:<24} mean {:.4g} per step, max {:.4g}, total {:.4g}\n", name, c.mean(),
               c.max, c.total);
  if (r.n_wall > 0)
    fmt::print(out,
               "  closest to a wall: {:.3g} dx from a face (t = {:.4g} s), {:.3g} dx from a "
               "wall particle\n",
               r.min_wall_distance, r.min_wall_time, r.min_wall_particle_distance);
  if (r.n_fluid_removed > 0)
    fmt::print(out,
               "  removed, having left the domain: {} fluid particle{}, {:.6g} kg ({:.3g} % of the "
               "fluid mass), carrying {:.6g} J\n",
               r.n_fluid_removed, r.n_fluid_removed > 1 ? "s" : "", r.removed.mass,
               r.first.mass > 0 ? 100.0 * r.removed.mass / r.first.mass : 0.0, r.removed.total());
  fmt::print(out,
             "  fastest fluid particle {:.3g} m/s (t = {:.4g} s; v_ref {:.3g} m/s, watchdog bound "
             "{:.3g} m/s)\n",
             r.max_speed, r.max_speed_time, r.resolved.v_ref, r.resolved.speed_bound);
  fmt::print(out, "  max density error {:.3g} %; energy {:.6g} J -> {:.6g} J; mass {:.6g} kg\n",
             100.0 * r.max_density_error, r.first.total(), r.last.total(), r.last.mass);
}

}  // namespace hybridsph
