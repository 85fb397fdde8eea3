"""Field-run analysis: the paper's tracking figures from recorded bags (``orchard-nav analyze``).

``metrics`` holds the figures shared with the simulator benchmark (``count_oscillations``,
``lateral_errors``); ``analyze`` is the entry (read a bag, compute everything): ``loading`` reads
the run (topic roles, clock, cleaning) into a ``run.RunData``, ``figures/`` holds a module per
figure family (with ``trajectory`` and ``latency`` beside them) and ``result`` what comes out;
``options`` are the flags; ``report`` writes summary.md, figures.json and the plots.
"""
from .metrics import count_oscillations, lateral_errors, project_to_path
from .analyze import (AnalysisOptions, AnalysisResult, FIGURE_KEYS, analyze_bag, analyze_run,
                      load_run)
from .report import write_report

__all__ = ["count_oscillations", "lateral_errors", "project_to_path", "AnalysisOptions",
           "AnalysisResult", "FIGURE_KEYS", "analyze_bag", "analyze_run", "load_run",
           "write_report"]
