#!/usr/bin/env bash
# The ROS 1 navigation stack (move_base, nav_core, costmap_2d, the stock planners, amcl,
# map_server) and ROS 1's pluginlib / class_loader, for building and running the move_base
# plugins. Debian 12 ships none of it (its pluginlib and class_loader are ROS 2's), so the
# upstream sources are built here, out of tree, once per machine:
#
#   ORCHARD_NAVIGATION_SRC=<folder>  a folder holding the upstream tarballs (see ../shared/vendor/
#                                    README.md): checked against the sha256 below, unpacked and
#                                    built in a cache folder keyed by those hashes, so a second
#                                    run builds nothing;
#   unset                            a stack already installed (Ubuntu's ros-noetic-navigation,
#                                    /opt/ros/<distro> with move_base) is used as it is.
#
# Prints the setup.bash to source (the only line on stdout; progress goes to stderr). Exit code
# 3: no stack found and no sources given (callers skip what needs the stack; with
# --quiet-if-missing without a message); any other non-zero code is a failure.
#
#   ORCHARD_CACHE    cache root (default ~/.cache/orchard_plugins); the workspace is
#                    $ORCHARD_CACHE/navigation-<hash>
#   ORCHARD_JOBS     parallel compile jobs (default 2)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
log() { echo "[navigation] $*" >&2; }

# The tarballs this script knows how to build (git archive of each noetic-devel commit).
declare -A SHA256=(
  [ros-navigation-noetic-9ad6441.tar.gz]=758c27ef58ae924640c6332a8192c30e0563cbed604a40b4251371d39acf3b10
  [ros-pluginlib-noetic-5fb0f10.tar.gz]=402290c083c979ce60c67e44fdc07678c01b6b6e649c6c3a954f7a0814bd0363
  [ros-class_loader-noetic-9f3288d.tar.gz]=70d04dcb84be3af919a1870ded2c1420cde6659425af1a548178722e2c3e4a99
)
# navigation's packages that nobody here uses (the rest: move_base and what it loads, the stock
# planners for the comparison, amcl and map_server for robot.launch's bring-up).
SKIP_PACKAGES=(navigation carrot_planner fake_localization move_slow_and_clear)
# Debian packages these sources need beyond bootstrap.sh's (checked with apt-cache policy on
# Debian 12). libangles-dev is ROS 2's angles (ament); header-only, it serves ROS 1 code too.
APT_PACKAGES=(
  libangles-dev liblaser-geometry-dev libtf2-sensor-msgs-dev libmap-msgs-dev libstd-srvs-dev
  libdiagnostic-updater-dev libdiagnostic-msgs-dev libpoco-dev libtinyxml2-dev
  libconsole-bridge-dev libboost-dev ros-cmake-modules librosbag-dev libmessage-filters-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  libbullet-dev libsdl1.2-dev libsdl-image1.2-dev libyaml-cpp-dev   # map_server
)

installed_stack() {
  # An installed ROS 1 stack with move_base: the sourced distro first, then /opt/ros/*.
  local d
  for d in ${ROS_DISTRO:+/opt/ros/$ROS_DISTRO} /opt/ros/*; do
    if [ -f "$d/setup.bash" ] && [ -f "$d/share/move_base/package.xml" ] \
       && [ -f "$d/share/nav_core/package.xml" ]; then
      echo "$d/setup.bash"
      return 0
    fi
  done
  return 1
}

if [ -z "${ORCHARD_NAVIGATION_SRC:-}" ]; then
  if setup="$(installed_stack)"; then
    log "using the installed navigation stack: $setup"
    echo "$setup"
    exit 0
  fi
  # (the caller that skips on 3 says so itself)
  [ "${1:-}" = "--quiet-if-missing" ] || log "no navigation stack installed and ORCHARD_NAVIGATION_SRC not set"
  exit 3
fi

src="$ORCHARD_NAVIGATION_SRC"
[ -d "$src" ] || { log "ORCHARD_NAVIGATION_SRC=$src is not a folder"; exit 1; }
hashes=""
for f in $(printf '%s\n' "${!SHA256[@]}" | sort); do
  [ -f "$src/$f" ] || { log "$src/$f is missing (ORCHARD_NAVIGATION_SRC must hold ${!SHA256[*]})"; exit 1; }
  got="$(sha256sum "$src/$f" | cut -d' ' -f1)"
  if [ "$got" != "${SHA256[$f]}" ]; then
    log "$src/$f: sha256 $got, expected ${SHA256[$f]}"
    exit 1
  fi
  hashes+="$got "
done
# The key covers the sources and how they are built (the skipped packages, the build type).
key="$(echo "$hashes ${SKIP_PACKAGES[*]} Release" | sha256sum | cut -c1-12)"
cache="${ORCHARD_CACHE:-$HOME/.cache/orchard_plugins}"
ws="$cache/navigation-$key"
setup="$ws/devel/setup.bash"
if [ -f "$ws/.complete" ] && [ -f "$setup" ]; then
  log "navigation stack already built: $ws"
  echo "$setup"
  exit 0
fi

mkdir -p "$cache"
# One build at a time per workspace (two CI jobs or a user and a test on one machine).
exec 9>"$ws.lock"
flock 9
if [ -f "$ws/.complete" ] && [ -f "$setup" ]; then
  log "navigation stack built meanwhile: $ws"
  echo "$setup"
  exit 0
fi

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  log "installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}" >&2
fi

# A half-finished earlier build is continued (catkin_make is incremental); the sources are
# unpacked only once.
if [ ! -f "$ws/.unpacked" ]; then
  rm -rf "$ws"
  mkdir -p "$ws/src"
  for f in "${!SHA256[@]}"; do tar -xzf "$src/$f" -C "$ws/src"; done
  for p in "${SKIP_PACKAGES[@]}"; do touch "$ws/src/navigation/$p/CATKIN_IGNORE"; done
  touch "$ws/.unpacked"
fi

log "building the navigation stack in $ws (log: $ws/build.log)"
start=$(date +%s)
# catkin's CMake must run on the system Python (catkin_pkg is there), and a python3 first on
# PATH (a venv's or pyenv's) makes base_local_planner's config fail on ROS 2's angles with "No
# module named 'ament_package'". So a clean environment: Debian's ROS only.
if ! env -i HOME="$HOME" PATH=/usr/bin:/bin LANG=C.UTF-8 \
    catkin_make -C "$ws" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
    -DCATKIN_ENABLE_TESTING=OFF -DCMAKE_BUILD_TYPE=Release -j"${ORCHARD_JOBS:-2}" > "$ws/build.log" 2>&1; then
  tail -40 "$ws/build.log" >&2
  log "build failed (log: $ws/build.log)"
  exit 1
fi
touch "$ws/.complete"
log "built in $(( $(date +%s) - start )) s: $ws"
echo "$setup"
