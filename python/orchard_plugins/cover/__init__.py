"""The weeding job: cover every tree row of an orchard block.

map -> rows (``rows``) -> passes, order and direction, headland transitions (``route``) ->
execution in the simulator (``execute``) -> coverage from the driven trajectory (``coverage``).
See docs/coverage.md.
"""
from .rows import Row, RowError, RowParams, detect_rows, load_rows_yaml, rows_from_occupancy, rows_from_points

__all__ = ["Row", "RowError", "RowParams", "detect_rows", "load_rows_yaml", "rows_from_occupancy",
           "rows_from_points"]
