"""The package imports, and its version is one number everywhere."""
import pathlib
import re

import orchard_plugins

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_version_matches_package_xml_and_pyproject():
    xml = (ROOT / "package.xml").read_text()
    toml = (ROOT / "pyproject.toml").read_text()
    assert re.search(r"<version>([^<]+)</version>", xml).group(1) == orchard_plugins.__version__
    assert re.search(r'^version = "([^"]+)"', toml, re.M).group(1) == orchard_plugins.__version__
