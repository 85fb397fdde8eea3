"""The planners and the device codecs are two libraries and two modules (CMakeLists.txt):
orchard_core / `_core` holds no codec, orchard_devices / `_devices` no planner, and neither
library's sources include the other's headers (they share header-only headers only), so a
planner user does not carry serial codecs and a driver user does not build the planners."""
import json
import pathlib
import re
import shutil
import subprocess

import pytest

from orchard_plugins import _core, _devices

ROOT = pathlib.Path(__file__).resolve().parents[2]

# What bind_protocols.cpp defines at the top of _devices, and a few of each planner binding's.
CODEC_NAMES = {"rplidar", "base", "wheel_speeds_from_twist", "twist_from_wheel_speeds", "integrate_arc",
               "integrate_wheel_travel", "WheelSpeeds", "WheelCommandStatus"}
PLANNER_NAMES = {"ImprovedAStar", "AStarParams", "smooth_path", "DistanceField", "inflate_costs", "Footprint",
                 "ImprovedDWA", "DWAParams", "ObstacleTracker", "GlobalPath", "beam_poses"}

# Headers both libraries may include: no .cpp behind them, so including one links nothing.
SHARED_HEADER_ONLY = {"pose.h", "call_mutex.h"}

INCLUDE = re.compile(r'^\s*#\s*include\s+"orchard_plugins/([^"]+)"', re.M)


def public(module):
    return {n for n in dir(module) if not n.startswith("_")}


def files(*patterns):
    found = sorted(p for pattern in patterns for p in ROOT.glob(pattern))
    assert found, patterns
    return found


CORE_FILES = files("src/*.cpp", "src/critics/*.cpp", "src/dwa/*.cpp", "include/orchard_plugins/*.h",
                   "include/orchard_plugins/critics/*.h", "include/orchard_plugins/dwa/*.h",
                   "src/bindings/*.cpp", "src/bindings/*.h", "src/ros/*", "test/cpp/*.cpp", "test/cpp/*.h")
DEVICE_FILES = files("src/devices/*.cpp", "include/orchard_plugins/devices/*.h", "src/bindings/devices/*.cpp",
                     "test/cpp/devices/*.cpp")


def test_core_module_has_no_codec_and_devices_module_no_planner():
    assert public(_devices) >= CODEC_NAMES
    assert public(_core) >= PLANNER_NAMES
    assert not public(_core) & CODEC_NAMES
    assert not public(_devices) & PLANNER_NAMES
    assert not public(_core) & public(_devices), "a name bound in both modules"
    assert pathlib.Path(_core.__file__).parent == pathlib.Path(_devices.__file__).parent
    assert _core.__file__ != _devices.__file__


@pytest.mark.parametrize("path", CORE_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_core_sources_include_no_device_header(path):
    included = INCLUDE.findall(path.read_text())
    assert not [h for h in included if h.startswith("devices/")]


@pytest.mark.parametrize("path", DEVICE_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_device_sources_include_their_own_headers_and_header_only_ones(path):
    included = INCLUDE.findall(path.read_text())
    assert not [h for h in included if not h.startswith("devices/") and h not in SHARED_HEADER_ONLY]


def test_shared_headers_are_header_only():
    for header in SHARED_HEADER_ONLY:
        assert (ROOT / "include" / "orchard_plugins" / header).is_file()
        assert not list(ROOT.glob("src/**/" + header.replace(".h", ".cpp")))


def cmake_targets(build):
    """name -> codemodel target object of a configured build (CMake's file API)."""
    reply = build / ".cmake" / "api" / "v1" / "reply"
    index = json.loads(max(reply.glob("index-*.json")).read_text())
    codemodel = json.loads((reply / index["reply"]["codemodel-v2"]["jsonFile"]).read_text())
    targets = {}
    for ref in codemodel["configurations"][0]["targets"]:
        targets[ref["name"]] = json.loads((reply / ref["jsonFile"]).read_text())
    return targets


@pytest.mark.slow
def test_cmake_targets_keep_the_libraries_apart(tmp_path):
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("no cmake")
    build = tmp_path / "build"
    query = build / ".cmake" / "api" / "v1" / "query" / "codemodel-v2"
    query.parent.mkdir(parents=True)
    query.touch()
    run = subprocess.run([cmake, "-S", str(ROOT), "-B", str(build), "-DORCHARD_NO_ROS=ON",
                          "-DORCHARD_BUILD_PYTHON=ON", "-DORCHARD_BUILD_TESTS=ON"],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert run.returncode == 0, run.stdout
    targets = cmake_targets(build)
    ids = {t["id"]: name for name, t in targets.items()}

    def sources(name):
        return {s["path"] for s in targets[name].get("sources", [])}

    def depends(name):
        return {ids[d["id"]] for d in targets[name].get("dependencies", [])}

    device_sources = {str(p.relative_to(ROOT)) for p in ROOT.glob("src/devices/*.cpp")}
    assert {pathlib.Path(s).name for s in device_sources} >= {"rplidar_protocol.cpp", "rplidar_express.cpp",
                                                                "base_protocol.cpp", "diff_drive.cpp"}
    assert {s for s in sources("orchard_devices") if s.endswith(".cpp")} == device_sources
    core_sources = sources("orchard_core")
    assert core_sources and not core_sources & device_sources
    assert not [s for s in core_sources if "devices" in s]
    assert "orchard_devices" not in depends("orchard_core")
    assert "orchard_core" not in depends("orchard_devices")
    assert "orchard_core" in depends("_core") and "orchard_devices" not in depends("_core")
    assert "orchard_devices" in depends("_devices") and "orchard_core" not in depends("_devices")
    gtests = {name for name in targets if name.startswith("test_")}
    device_gtests = {p.stem for p in ROOT.glob("test/cpp/devices/test_*.cpp")}
    assert device_gtests and device_gtests <= gtests, "googletest not found?"
    for name in gtests:
        own, other = ("orchard_devices", "orchard_core") if name in device_gtests else ("orchard_core", "orchard_devices")
        assert own in depends(name) and other not in depends(name), name
