"""setup.py (catkin's catkin_python_setup) lists every Python package of the project: a package
left out is missing from a catkin install (the cover job was, until this test)."""
import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_setup_py_lists_every_package():
    tree = ast.parse((ROOT / "setup.py").read_text())
    listed = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "packages":
            listed = {ast.literal_eval(e) for e in node.value.elts}
    src = ROOT / "python"
    found = {".".join(p.parent.relative_to(src).parts) for p in src.glob("orchard_plugins/**/__init__.py")}
    assert listed, "no packages=[...] in setup.py"
    assert found - listed == set(), f"packages missing from setup.py: {sorted(found - listed)}"
    assert listed - found == set(), f"setup.py names packages that do not exist: {sorted(listed - found)}"
