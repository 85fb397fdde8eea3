"""The package builds with catkin_make in a fresh workspace against Debian's ROS: the core and the
device codecs, their Python modules, the node wrappers and the dynamic_reconfigure configs of the plugins; the move_base
plugins and their gtests (test/ros_cpp) are skipped cleanly (no navigation stack)."""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
#: Debian's ROS 1 dynamic_reconfigure (python3-dynamic-reconfigure + its -dev package).
HAVE_DYNRECONF = bool(list(pathlib.Path("/usr/lib").glob("*/cmake/dynamic_reconfigure/dynamic_reconfigureConfig.cmake")))
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_catkin_make_builds_the_package(tmp_path):
    if shutil.which("catkin_make") is None:
        pytest.fail("catkin_make is not installed (Debian's catkin): run scripts/bootstrap.sh")
    src = tmp_path / "src"
    src.mkdir()
    (src / "orchard_plugins").symlink_to(ROOT)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("ROS_", "CMAKE_PREFIX", "PYTHONPATH"))}
    # catkin and its Python are Debian's; a python3 found earlier on PATH must not be used.
    env["PATH"] = os.pathsep.join(["/usr/bin", "/bin", env.get("PATH", "")])
    env["PWD"] = str(tmp_path)
    jobs = os.environ.get("ORCHARD_JOBS", "2")
    out = subprocess.run(
        ["catkin_make", "-C", str(tmp_path), "-DPYTHON_EXECUTABLE=/usr/bin/python3", "-DCMAKE_BUILD_TYPE=Release",
         "-DORCHARD_BUILD_TESTS=OFF", "-DCATKIN_ENABLE_TESTING=ON", f"-j{jobs}", "all", "tests"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    log = out.stdout[-4000:] + out.stderr[-3000:]
    assert out.returncode == 0, log
    assert "the move_base plugins are not built" in out.stdout, log
    devel = tmp_path / "devel"
    for module in ("_core", "_devices"):
        assert list((devel / "lib" / "python3" / "dist-packages" / "orchard_plugins").glob(module + "*.so")), log
    for library in ("orchard_core", "orchard_devices"):  # exported to packages that build on ours
        assert (devel / "lib" / f"lib{library}.a").is_file(), library
    for node in ("orchard_sim_node", "orchard_nav_node"):
        assert os.access(devel / "lib" / "orchard_plugins" / node, os.X_OK), node
    assert not list(devel.glob("lib/liborchard_*_planner.so"))
    assert not (devel / "lib" / "orchard_plugins" / "orchard_ros_plugins_gtest").exists()
    py_cfg = devel / "lib" / "python3" / "dist-packages" / "orchard_plugins" / "cfg"
    if HAVE_DYNRECONF:
        assert "dynamic_reconfigure configs: ON" in out.stdout, log
        for name in ("ImprovedAStarPlanner", "ImprovedDWAPlanner"):
            assert (devel / "include" / "orchard_plugins" / f"{name}Config.h").is_file(), name
            assert (py_cfg / f"{name}Config.py").is_file(), name
    else:
        assert "dynamic_reconfigure configs: OFF" in out.stdout, log
    # the devel space resolves the package and imports the module built there
    check = subprocess.run(["bash", "-c", "source devel/setup.bash && rospack find orchard_plugins && "
                            f"{sys.executable} -c 'import orchard_plugins._core as c, orchard_plugins._devices as d; "
                            "print(c.__file__, d.__file__)'"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert check.returncode == 0, check.stderr
    lines = check.stdout.split()
    assert pathlib.Path(lines[0]).resolve() == ROOT.resolve()
    assert str(devel) in lines[1] and str(devel) in lines[2]
    if HAVE_DYNRECONF:
        # The generated Python configs import from the devel space and carry the C++ defaults.
        script = textwrap.dedent("""
            import math
            from orchard_plugins import _core
            from orchard_plugins.cfg import ImprovedAStarPlannerConfig as A, ImprovedDWAPlannerConfig as D
            for cfg, cpp in ((A.defaults, _core.AStarParams()), (D.defaults, _core.DWAParams())):
                for name, value in cfg.items():
                    c = getattr(cpp, name)
                    c = c.name if hasattr(c, "name") else c
                    assert value == c or math.isclose(value, c), (name, value, c)
            print(len(A.defaults), len(D.defaults))
        """)
        gen = subprocess.run(["bash", "-c", f"source devel/setup.bash && {sys.executable} -c '{script}'"],
                             cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
        assert gen.returncode == 0, gen.stdout + gen.stderr
        # every field of the two .cfg files (one `<group>.add("name", ...)` line each)
        n_cfg = [len(re.findall(r'^\w+\.add\("', (ROOT / "cfg" / f"{name}.cfg").read_text(), re.M))
                 for name in ("ImprovedAStarPlanner", "ImprovedDWAPlanner")]
        assert gen.stdout.split() == [str(n) for n in n_cfg], gen.stdout
