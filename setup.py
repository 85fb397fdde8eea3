# Used by catkin only (catkin_python_setup); pip builds from pyproject.toml with scikit-build-core.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=[
    "orchard_plugins", "orchard_plugins.sim", "orchard_plugins.bench", "orchard_plugins.drivers",
    "orchard_plugins.ros", "orchard_plugins.analysis", "orchard_plugins.analysis.figures",
    "orchard_plugins.bagio", "orchard_plugins.cover"],
    package_dir={"": "python"}))
