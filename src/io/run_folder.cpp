// Run identity and the folder's claim (run_folder.hpp).
#include "run_folder.hpp"

#include "fnv.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <unistd.h>

namespace hybridsph::io {
namespace {

constexpr const char* kMarkerText =
    "A hybridsph run's output folder: hybridsph --overwrite may delete the files a run writes "
    "here.\n";

/// Writes all of `text` to `fd`; false on an error (errno set).
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string new_run_id() {
  std::random_device device;
  const std::uint64_t id = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  return fmt::format("{:016x}", id);
}

std::string case_hash(const std::string& yaml, const std::vector<std::string>& overrides) {
  std::uint64_t h = fnv(yaml.data(), yaml.size());
  for (const auto& o : overrides) {
    h = fnv("", 1, h);  // a NUL before each override
    const std::string line = o + '\n';
    h = fnv(line.data(), line.size(), h);
  }
  return fmt::format("{:016x}", h);
}

std::string claim_folder(const std::filesystem::path& file, const RunIdentity& identity) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return "another run has claimed it (" + file.filename().string() + ")";
    return fmt::format("it cannot be written ({})", std::strerror(errno));
  }
  const std::string text =
      std::string(kMarkerText) + "run: " + identity.run_id + "\ncase: " + identity.case_hash + "\n";
  const bool written = write_all(fd, text);
  const int error = errno;
  if (::close(fd) != 0 || !written) {
    ::unlink(file.c_str());
    return fmt::format("it cannot be written ({})", std::strerror(written ? errno : error));
  }
  return {};
}

RunIdentity read_marker(const std::filesystem::path& file) {
  RunIdentity out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("run: ", 0) == 0) out.run_id = line.substr(5);
    if (line.rfind("case: ", 0) == 0) out.case_hash = line.substr(6);
  }
  return out;
}

std::string unwritable(const std::filesystem::path& dir) {
  const std::filesystem::path probe = dir / fmt::format(".hybridsph-probe-{}", ::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return {};
}

}  // namespace hybridsph::io
