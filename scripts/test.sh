#!/usr/bin/env bash
# The whole test suite: gtests of the core (a core-only CMake build, no ROS), a catkin build
# of the package against Debian's ROS, and pytest (bindings, simulator, drivers on pseudo-
# terminals, ROS nodes against a roscore the tests start and stop themselves). With the ROS 1
# navigation stack (ORCHARD_NAVIGATION_SRC=<folder of its upstream tarballs>, or installed:
# scripts/navigation.sh) also the move_base plugins built, gtested and run inside move_base.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/bootstrap.sh
VENV="${ORCHARD_VENV:-$here/.venv}"
jobs="${ORCHARD_JOBS:-2}"
# ROS nodes started by the tests run `#!/usr/bin/env python3`: make that the venv's Python.
export PATH="$VENV/bin:$PATH"
mkdir -p build

# The package in a catkin workspace over the navigation stack's ($1: its setup.bash; $2: the
# workspace, outside the checkout: roslib's resource search walks the whole package folder and
# would follow the workspace's link back into it), then plugins.test and pluginlib's list.
movebase_checks() {
  local nav_setup="$1" ws="$2" t0 log out
  mkdir -p "$ws/src"
  ln -sfn "$here" "$ws/src/orchard_plugins"
  # Debian's ROS and the stack's only, with catkin on the system Python (a python3 first on PATH
  # breaks catkin's CMake; see scripts/navigation.sh). The venv's Python runs the node wrappers.
  in_ws() {
    local setup="$1"
    shift
    mkdir -p "$ws/ros_home"
    env -i HOME="$HOME" PATH=/usr/bin:/bin LANG=C.UTF-8 ROS_HOME="$ws/ros_home" ROS_IP=127.0.0.1 \
      bash -c 'source "$0" && export ROS_PACKAGE_PATH="$ROS_PACKAGE_PATH:/usr/share" && exec "$@"' \
      "$setup" "$@"
  }
  echo "[test] move_base plugins: catkin build over $(dirname "$nav_setup")"
  t0=$(date +%s)
  log="$ws/catkin.log"
  # --force-cmake: configured every run, so the log always says what CMake found.
  if ! in_ws "$nav_setup" catkin_make --force-cmake -C "$ws" -DPYTHON_EXECUTABLE="$VENV/bin/python" \
      -DCMAKE_BUILD_TYPE=Release -DORCHARD_BUILD_PYTHON=OFF -DORCHARD_BUILD_TESTS=OFF \
      -DCATKIN_ENABLE_TESTING=ON -j"$jobs" all tests > "$log" 2>&1; then
    tail -60 "$log"; echo "[test] catkin build with the navigation stack FAILED"; exit 1
  fi
  grep -q "navigation stack found, building the move_base plugins" "$log" \
    || { grep "orchard_plugins:" "$log" || true; echo "[test] the move_base plugins were not configured"; exit 1; }
  grep -q "dynamic_reconfigure configs: ON" "$log" \
    || { echo "[test] dynamic_reconfigure configs were not generated"; exit 1; }
  for f in "$ws/devel/lib/liborchard_global_planner.so" "$ws/devel/lib/liborchard_local_planner.so" \
           "$ws/devel/include/orchard_plugins/ImprovedAStarPlannerConfig.h" \
           "$ws/devel/include/orchard_plugins/ImprovedDWAPlannerConfig.h" \
           "$ws/devel/lib/orchard_plugins/orchard_ros_plugins_gtest"; do
    [ -e "$f" ] || { echo "[test] missing after the catkin build: $f"; exit 1; }
  done
  echo "[test] catkin build: nav_core plugins and dynamic_reconfigure configs built ($(( $(date +%s) - t0 )) s)"

  # pluginlib finds both plugins through the package's nav_core exports.
  out="$(in_ws "$ws/devel/setup.bash" rospack plugins --attrib=plugin nav_core)"
  echo "$out" | sed 's/^/[test]   rospack plugins nav_core: /'
  for xml in orchard_plugins_global.xml orchard_plugins_local.xml; do
    echo "$out" | grep -q "^orchard_plugins .*/$xml$" \
      || { echo "[test] rospack plugins --attrib=plugin nav_core does not list $xml"; exit 1; }
  done

  # plugins.test: judged from gtest's own summary (rostest --text can exit 0 when a gtest
  # fails), and rostest's exit code as well.
  t0=$(date +%s)
  log="$ws/plugins_test.log"
  set +e
  in_ws "$ws/devel/setup.bash" rostest --text orchard_plugins plugins.test > "$log" 2>&1
  local rc=$? ran passed failed
  set -e
  ran="$(sed -n 's/^\[==========\] \([0-9]*\) tests\? from .* ran\..*/\1/p' "$log" | tail -1)"
  passed="$(sed -n 's/^\[  PASSED  \] \([0-9]*\) tests\?\..*/\1/p' "$log" | tail -1)"
  failed="$(sed -n 's/^\[  FAILED  \] \([0-9]*\) tests\?, listed below.*/\1/p' "$log" | tail -1)"
  echo "[test] plugins.test: ${ran:-?} tests ran, ${passed:-0} passed, ${failed:-0} failed, rostest exit $rc ($(( $(date +%s) - t0 )) s)"
  if [ $rc -ne 0 ] || [ -z "$ran" ] || [ "$ran" -eq 0 ] || [ "${passed:-0}" != "$ran" ] || [ -n "$failed" ]; then
    tail -80 "$log"; echo "[test] plugins.test FAILED"; exit 1
  fi
}

echo "[test] C++ core: build and gtest"
cmake -S . -B build/core -DORCHARD_NO_ROS=ON -DORCHARD_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=Release > build/core.log \
  || { tail -50 build/core.log; exit 1; }
cmake --build build/core -j"$jobs" >> build/core.log || { tail -50 build/core.log; exit 1; }
ctest --test-dir build/core --output-on-failure --no-tests=error -j"$jobs"

# The move_base plugins against the real navigation stack (scripts/navigation.sh: built from
# the upstream sources in ORCHARD_NAVIGATION_SRC, or an installed stack): the catkin build of
# this package with the plugins, their gtests over the real costmap_2d, pluginlib's view, and
# (in pytest) move_base closed loops. The workspace's environment is sourced only in subshells:
# pytest's other tests keep Debian's ROS alone.
echo "[test] navigation stack"
set +e
nav_setup="$(bash scripts/navigation.sh --quiet-if-missing)"
nav_rc=$?
set -e
unset ORCHARD_MOVEBASE_SETUP
if [ $nav_rc -eq 3 ]; then
  echo "[test] move_base checks SKIPPED: no navigation stack; set ORCHARD_NAVIGATION_SRC to the folder of its upstream tarballs (../shared/vendor)"
elif [ $nav_rc -ne 0 ]; then
  echo "[test] scripts/navigation.sh failed (exit $nav_rc)"
  exit 1
else
  # One workspace per checkout and stack, built incrementally.
  ws="${ORCHARD_CACHE:-$HOME/.cache/orchard_plugins}/catkin-$(echo "$here $nav_setup" | sha256sum | cut -c1-12)"
  movebase_checks "$nav_setup" "$ws"
  export ORCHARD_MOVEBASE_SETUP="$ws/devel/setup.bash"
fi

echo "[test] Python: pytest"
# The independent tests run on every core (pytest-xdist, a test file per worker: a file's
# fixtures are built once); the ROS tests (marker `ros`: roscores, launch files, closed loops
# against the clock) after them, one at a time, so that no two closed loops share the cores.
# Arguments go to one plain pytest run instead. Exit code 5 (no tests collected) is a failure
# here, as every other non-zero code.
if [ $# -gt 0 ]; then
  set +e
  "$VENV/bin/python" -m pytest -p no:cacheprovider "$@"
  rc=$?
  set -e
  if [ $rc -eq 5 ]; then echo "[test] pytest collected no tests: failing"; exit 1; fi
  exit $rc
fi
reports="$(mktemp -d)"
trap 'rm -rf "$reports"' EXIT
set +e
"$VENV/bin/python" -m pytest -p no:cacheprovider -n "$jobs" --dist loadfile -m "not ros" \
  --junitxml="$reports/parallel.xml"
rc_parallel=$?
"$VENV/bin/python" -m pytest -p no:cacheprovider -m ros --junitxml="$reports/ros.xml"
rc_ros=$?
set -e
# One closing line for both runs (each run's own summary is above).
"$VENV/bin/python" - "$reports/parallel.xml" "$reports/ros.xml" <<'PY'
import sys
import xml.etree.ElementTree as ET
n = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
for path in sys.argv[1:]:
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        continue
    for suite in ([root] if root.tag == "testsuite" else root.iter("testsuite")):
        for k in n:
            n[k] += int(suite.get(k, 0))
failed = n["failures"] + n["errors"]
print(f"pytest: {n['tests'] - failed - n['skipped']} passed, {failed} failed, {n['skipped']} skipped")
PY
for rc in $rc_parallel $rc_ros; do
  if [ $rc -eq 5 ]; then echo "[test] a pytest run collected no tests: failing"; exit 1; fi
done
[ $rc_parallel -eq 0 ] && [ $rc_ros -eq 0 ] || exit 1
