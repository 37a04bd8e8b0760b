#include "hybridsph/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <sstream>

namespace hybridsph {

namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string number(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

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
  // Communication share: time in migration, halo build and refresh over the wall time.
  double comm_max = r.comm_seconds, bytes = r.bytes_sent;
  MPI_Allreduce(MPI_IN_PLACE, &comm_max, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(MPI_IN_PLACE, &bytes, 1, MPI_DOUBLE, MPI_SUM, comm);
  r.bytes_sent = bytes;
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
  double dp = 0.0;
  for (int k = 0; k < 3; ++k) dp += std::pow(b.momentum[k] - a.momentum[k], 2);

  std::ofstream f(path.string() + ".tmp");
  f << "{\n";
  f << "  \"case\": " << json_string(r.case_name) << ",\n";
  f << "  \"method\": " << json_string(r.method) << ",\n";
  f << "  \"status\": " << json_string(r.status) << ",\n";
  if (!r.status_reason.empty())
    f << "  \"status_reason\": " << json_string(r.status_reason) << ",\n";
  f << "  \"dimension\": " << r.dimension << ",\n";
  f << "  \"ranks\": " << r.ranks << ",\n";
  f << "  \"decomposition\": " << json_string(r.decomposition) << ",\n";
  f << "  \"particles\": {\"fluid\": " << r.n_fluid << ", \"wall\": " << r.n_wall << "},\n";
  f << "  \"steps\": " << r.steps << ",\n";
  f << "  \"time\": " << number(r.time) << ",\n";
  f << "  \"wall_seconds\": " << number(r.wall_seconds) << ",\n";
  f << "  \"particle_steps_per_second\": " << number(r.particle_steps_per_second) << ",\n";
  f << "  \"snapshots\": " << r.snapshots << ",\n";
  f << "  \"phases\": [";
  for (std::size_t k = 0; k < r.phases.size(); ++k)
    f << (k ? ", " : "") << json_string(r.phases[k]);
  f << "],\n";
  f << "  \"timers\": {\n";
  for (std::size_t k = 0; k < r.timer_names.size(); ++k)
    f << "    " << json_string(r.timer_names[k]) << ": {\"max\": " << number(r.timer_max[k])
      << ", \"mean\": " << number(r.timer_mean[k]) << "}"
      << (k + 1 < r.timer_names.size() ? "," : "") << "\n";
  f << "  },\n";
  f << "  \"counters\": {";
  std::size_t kc = 0;
  for (const auto& [name, c] : r.counters)
    f << (kc++ ? ",\n" : "\n") << "    " << json_string(name) << ": {\"mean\": " << number(c.mean())
      << ", \"max\": " << number(c.max) << ", \"total\": " << number(c.total) << "}";
  f << (r.counters.empty() ? "},\n" : "\n  },\n");
  f << "  \"communication_share\": " << number(r.comm_share) << ",\n";
  f << "  \"bytes_sent\": " << number(r.bytes_sent) << ",\n";
  f << "  \"load_imbalance\": " << number(r.load_imbalance) << ",\n";
  f << "  \"max_density_error\": " << number(r.max_density_error) << ",\n";
  f << "  \"final_density_error\": " << number(b.max_density_error) << ",\n";
  f << "  \"energy\": {\"kinetic\": " << number(b.kinetic) << ", \"gravity\": " << number(b.gravity)
    << ", \"potential\": " << number(b.potential) << ", \"heat\": " << number(b.heat)
    << ", \"total\": " << number(b.total()) << ", \"initial_total\": " << number(a.total())
    << "},\n";
  f << "  \"drift\": {\"mass\": " << number(relative_drift(b.mass, a.mass, a.mass))
    << ", \"momentum\": " << number(std::sqrt(dp) / p_scale)
    << ", \"energy\": " << number(relative_drift(b.total(), a.total(), e_scale)) << "},\n";
  f << "  \"resolved\": {\"support\": " << number(r.resolved.support)
    << ", \"expected_neighbours\": " << number(r.resolved.expected_neighbours)
    << ", \"c0\": " << number(r.resolved.c0) << ", \"v_ref\": " << number(r.resolved.v_ref)
    << ", \"dt\": " << number(r.resolved.dt) << ", \"cfl\": " << (r.resolved.cfl ? "true" : "false")
    << "}\n";
  f << "}\n";
  f.close();
  std::filesystem::rename(path.string() + ".tmp", path);
}

void print_report(std::FILE* out, const RunReport& r) {
  std::fprintf(out, "\nsummary: %lld steps to t = %.4g s in %.2f s wall, %.3g particle-steps/s\n",
               static_cast<long long>(r.steps), r.time, r.wall_seconds,
               r.particle_steps_per_second);
  std::fprintf(out, "  %-24s %10s %10s %7s\n", "section", "max [s]", "mean [s]", "share");
  for (std::size_t k = 0; k < r.timer_names.size(); ++k)
    std::fprintf(out, "  %-24s %10.3f %10.3f %6.1f%%\n", r.timer_names[k].c_str(), r.timer_max[k],
                 r.timer_mean[k],
                 r.wall_seconds > 0 ? 100.0 * r.timer_max[k] / r.wall_seconds : 0.0);
  std::fprintf(out, "  communication %.1f%% of wall time, load imbalance %.3f (max/mean)\n",
               100.0 * r.comm_share, r.load_imbalance);
  for (const auto& [name, c] : r.counters)
    std::fprintf(out, "  %-24s mean %.4g per step, max %.4g, total %.4g\n", name.c_str(), c.mean(),
                 c.max, c.total);
  std::fprintf(out, "  max density error %.3g %%; energy %.6g J -> %.6g J; mass %.6g kg\n",
               100.0 * r.max_density_error, r.first.total(), r.last.total(), r.last.mass);
}

}  // namespace hybridsph
