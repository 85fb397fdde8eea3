#!/usr/bin/env bash
# Set-up shared by the README's two commands: Debian packages, a virtual environment on the
# system Python (Debian's rospy is built for /usr/bin/python3, so the venv sees system
# site-packages), and the package itself built by scikit-build-core.
# Idempotent: a second run installs nothing new and rebuilds only what changed.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

APT_PACKAGES=(
  build-essential cmake libeigen3-dev pybind11-dev libgtest-dev googletest   # the C++ core + gtests
  python3-venv python3-dev python3-pip python3-catkin-pkg                    # venv, catkin's python
  ros-core-dev python3-rospy python3-rostest python3-roslaunch python3-rosmaster rosbash
  python3-rosbag python3-actionlib python3-tf2-ros libtf2-ros-dev pluginlib-dev
  libactionlib-dev ros-move-base-msgs python3-move-base-msgs python3-rosunit   # ROS 1 side
  python3-std-msgs python3-geometry-msgs python3-nav-msgs python3-sensor-msgs     # messages
  python3-visualization-msgs python3-tf2-msgs python3-rosgraph-msgs python3-actionlib-msgs
  python3-diagnostic-msgs python3-genpy python3-genmsg
  libtf2-dev libtf2-geometry-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libsensor-msgs-dev
  libvisualization-msgs-dev libmove-base-msgs-dev                   # the catkin build's C++ deps
  python3-dynamic-reconfigure libdynamic-reconfigure-config-init-mutex-dev  # the plugins' cfg/
)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[bootstrap] installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

VENV="${ORCHARD_VENV:-$here/.venv}"
if [ ! -x "$VENV/bin/python" ]; then
  echo "[bootstrap] creating virtual environment $VENV (system Python, with system site-packages)"
  /usr/bin/python3 -m venv --system-site-packages "$VENV"
  "$VENV/bin/python" -m pip install --quiet --upgrade pip
fi

echo "[bootstrap] building and installing orchard_plugins into $VENV"
"$VENV/bin/python" -m pip install --quiet ".[test]"
echo "[bootstrap] ready: $("$VENV/bin/python" -c 'import orchard_plugins as o; print("orchard_plugins", o.__version__)')"
