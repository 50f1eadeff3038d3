"""Tuning the schemes' gains by one procedure and one budget (``hexocp tune``).

- :mod:`.space`: the free parameters of each scheme and their ranges (the search space).
- :mod:`.objective`: the documented combination of the paper's four figures that a trial minimises.
- :mod:`.study`: Optuna's TPE sampler, through Ray Tune (``OptunaSearch``) or in this process, and
  what a study writes: the best gains as a preset, the trial log, and a plot.

Needs the optional extra ``hexocp[cluster]`` (``ray[tune]``, ``optuna``).
"""
