#!/usr/bin/env bash
# Configures and builds hybridsph (Release, optimised for this CPU) into build/release.
# A user's build never fails on a compiler warning: warnings as errors only when the developer
# or CI asks with HYBRIDSPH_WERROR=ON (.ci/run does).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release -DHYBRIDSPH_WERROR="${HYBRIDSPH_WERROR:-OFF}"
cmake --build --preset release
