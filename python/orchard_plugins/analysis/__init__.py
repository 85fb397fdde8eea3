"""Field-run analysis: the paper's tracking figures from recorded bags (``orchard-nav analyze``).

``metrics`` holds the figures shared with the simulator benchmark (``count_oscillations``,
``lateral_errors``); ``analyze`` reads a bag and computes everything; ``report`` writes
summary.md, figures.json and the plots.
"""
from .metrics import count_oscillations, lateral_errors, project_to_path
from .analyze import (AnalysisOptions, AnalysisResult, FIGURE_KEYS, analyze_bag, analyze_run,
                      load_run)
from .report import write_report

__all__ = ["count_oscillations", "lateral_errors", "project_to_path", "AnalysisOptions",
           "AnalysisResult", "FIGURE_KEYS", "analyze_bag", "analyze_run", "load_run",
           "write_report"]
