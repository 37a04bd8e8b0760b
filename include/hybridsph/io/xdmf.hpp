// XDMF descriptors of the snapshots, the files ParaView opens: one per snapshot (a spatial
// collection of the groups) and, per run, DIR/series.xmf (a temporal collection of the fluid)
// and DIR/walls.xmf (the walls of the last snapshot). They only reference the HDF5 datasets
// (by names relative to the .xmf), never hold the data.
#pragma once

#include "hybridsph/io/snapshot.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace hybridsph {

/// "snapshot_NNNNN": the file name of snapshot `index` without its extension.
std::string snapshot_stem(int index);

/// The text of DIR/snapshot_NNNNN.xmf: a spatial collection with one grid per group. Each
/// group is a Polyvertex grid, with the group's `id` dataset doubling as connectivity so that
/// the Xdmf3 readers make vertex cells too.
std::string snapshot_xdmf(const SnapshotInfo& info, const std::vector<SnapshotGroup>& groups);

/// Writes `text` to `file` through a temporary name, so readers never see half a file.
void write_text_atomically(const std::filesystem::path& file, const std::string& text);

/// Writes DIR/series.xmf, a temporal collection of the fluid of every snapshot written so far
/// (and DIR/walls.xmf for the wall group, when there is one). Call on rank 0 only. The layout
/// (fields) of every snapshot is taken from `groups_of_last`, its fluid particle count from its
/// SnapshotInfo::fluid_count (fluid removed through an open side changes it), or when that is
/// -1 from `groups_of_last`. Without a wall group, a stale DIR/walls.xmf is removed.
void write_series(const std::filesystem::path& dir, const std::vector<SnapshotInfo>& snapshots,
                  const std::vector<SnapshotGroup>& groups_of_last);

}  // namespace hybridsph
