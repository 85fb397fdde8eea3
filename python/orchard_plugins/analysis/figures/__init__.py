"""The figure families of the bag analysis, a module each; :func:`analysis.analyze.analyze_run`
calls them in order on one :class:`analysis.result.FigureSheet`.

``motion``: duration, distance, stops and stopped time. ``tracking``: tracking error to the plan
in force and errors at the key points. ``replans``: re-plans, goals, plan messages.
``velocity``: oscillations, velocity tracking errors, command latency. ``clearance``: the
smallest distance of the centre and of the footprint to an obstacle of the map.
"""
