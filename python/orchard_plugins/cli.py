"""`orchard-nav`: the project's command line.

Each sub-command lives beside the code it drives and registers itself through a
``register(subparsers)`` function that sets ``func`` on its parser:

- ``plan``    (orchard_plugins.plan_cli): plan once on a generated orchard and draw the path
- ``demo``, ``bench`` (orchard_plugins.bench.cli): simulated runs and scenario/suite benchmarks
- ``sweep``   (orchard_plugins.bench.sweep): parameter search over a suite
- ``analyze`` (orchard_plugins.analysis.cli): the paper's tracking figures from a recorded bag
- ``cover``   (orchard_plugins.cover.cli): the weeding job of an orchard block (route, simulation)
- ``bench-table`` (orchard_plugins.bench.table): the table of current figures the docs show
"""
import argparse
import importlib
import sys
import warnings

COMMAND_MODULES = (
    "orchard_plugins.plan_cli",
    "orchard_plugins.bench.cli",
    "orchard_plugins.bench.sweep",
    "orchard_plugins.analysis.cli",
    "orchard_plugins.cover.cli",
    "orchard_plugins.bench.table",
)


def build_parser():
    parser = argparse.ArgumentParser(prog="orchard-nav", description="Orchard navigation tools")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv=None):
    from .planner_config import LegacyShapeWarning

    # Python hides DeprecationWarnings outside __main__: a scenario file in the former planner
    # configuration shape would otherwise load without a word
    warnings.simplefilter("default", LegacyShapeWarning)
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
