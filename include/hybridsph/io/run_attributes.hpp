// What every snapshot of a run records about the run as HDF5 attributes of its root: the
// method and the numbers the case resolves to, so that a file explains itself.
#pragma once

#include "hybridsph/case.hpp"
#include "hybridsph/io/snapshot.hpp"
#include "hybridsph/scene.hpp"

#include <vector>

namespace hybridsph {

/// The root attributes of a run's snapshots: case (name), method (method.type), kernel, dx,
/// support, smoothing, c0, v_ref, dt (fixed, or the CFL step at rest), dt_mode (fixed / cfl),
/// rho0, n_fluid, n_wall, version, and every method parameter as method.KEY (its room's
/// MethodParams::entries(), defaults included; flags as the texts true / false).
std::vector<SnapshotAttribute> run_attributes(const Case& c, const Resolved& r);

}  // namespace hybridsph
