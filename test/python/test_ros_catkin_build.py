"""The package builds with catkin_make in a fresh workspace against Debian's ROS: the core, the
Python module and the node wrappers; the move_base plugins are skipped (no navigation stack)."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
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
         "-DORCHARD_BUILD_TESTS=OFF", f"-j{jobs}"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    log = out.stdout[-4000:] + out.stderr[-3000:]
    assert out.returncode == 0, log
    assert "the move_base plugins are not built" in out.stdout, log
    devel = tmp_path / "devel"
    assert list((devel / "lib" / "python3" / "dist-packages" / "orchard_plugins").glob("_core*.so")), log
    for node in ("orchard_sim_node", "orchard_nav_node"):
        assert os.access(devel / "lib" / "orchard_plugins" / node, os.X_OK), node
    assert not list(devel.glob("lib/liborchard_*_planner.so"))
    # the devel space resolves the package and imports the module built there
    check = subprocess.run(["bash", "-c", "source devel/setup.bash && rospack find orchard_plugins && "
                            f"{sys.executable} -c 'import orchard_plugins._core as c; print(c.__file__)'"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert check.returncode == 0, check.stderr
    lines = check.stdout.split()
    assert pathlib.Path(lines[0]).resolve() == ROOT.resolve()
    assert str(devel) in lines[1]
