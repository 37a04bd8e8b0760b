// Snapshot I/O in one include: the writer (parallel HDF5), the XDMF descriptors and the
// reader. The pieces live in include/hybridsph/io/; the columns a run writes are listed once,
// in hybridsph/io/fields.hpp.
#pragma once

#include "hybridsph/io/reader.hpp"
#include "hybridsph/io/snapshot.hpp"
#include "hybridsph/io/xdmf.hpp"
