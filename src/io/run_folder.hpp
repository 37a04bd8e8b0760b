#pragma once

// A run's identity and its claim on its output folder: the folder's marker (kRunMarker) and
// every checkpoint carry the run's id and its case's hash, so that a restart continues only
// the run that owns the folder; the marker is created exclusively, so that of two runs started
// into one folder only one gets it.

#include <filesystem>
#include <string>
#include <vector>

namespace hybridsph::io {

struct RunIdentity {
  std::string run_id;     ///< random, drawn when a fresh run starts; a restart keeps it
  std::string case_hash;  ///< of the case's text and its --set overrides
};

/// A new random run id (16 hex digits).
std::string new_run_id();

/// The hash of a case: its text and its overrides (16 hex digits).
std::string case_hash(const std::string& yaml, const std::vector<std::string>& overrides);

/// Creates the marker `file` exclusively, holding `identity`. Empty, or why it could not: it
/// exists (another run claimed the folder) or cannot be written.
std::string claim_folder(const std::filesystem::path& file, const RunIdentity& identity);

/// The identity a marker holds (empty fields: a marker written before identities).
RunIdentity read_marker(const std::filesystem::path& file);

/// Empty when `dir` takes a new file (a probe is created and removed), else why not.
std::string unwritable(const std::filesystem::path& dir);

}  // namespace hybridsph::io
