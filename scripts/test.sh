#!/usr/bin/env bash
# The whole test suite: gtests of the core (a core-only CMake build, no ROS), a catkin build
# of the package against Debian's ROS, and pytest (bindings, simulator, drivers on pseudo-
# terminals, ROS nodes against a roscore the tests start and stop themselves).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/bootstrap.sh
VENV="${ORCHARD_VENV:-$here/.venv}"
jobs="${ORCHARD_JOBS:-2}"
# ROS nodes started by the tests run `#!/usr/bin/env python3`: make that the venv's Python.
export PATH="$VENV/bin:$PATH"
mkdir -p build

echo "[test] C++ core: build and gtest"
cmake -S . -B build/core -DORCHARD_NO_ROS=ON -DORCHARD_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=Release > build/core.log \
  || { tail -50 build/core.log; exit 1; }
cmake --build build/core -j"$jobs" >> build/core.log || { tail -50 build/core.log; exit 1; }
ctest --test-dir build/core --output-on-failure --no-tests=error -j"$jobs"

echo "[test] Python: pytest"
# Exit code 5 (no tests collected) is a failure here, as every other non-zero code.
set +e
"$VENV/bin/python" -m pytest -p no:cacheprovider "$@"
rc=$?
set -e
if [ $rc -eq 5 ]; then echo "[test] pytest collected no tests: failing"; exit 1; fi
exit $rc
