"""Accuracy study: P(correct Betti numbers) over many seeds (no rclpy).

- :mod:`.scenarios` — what is simulated (the paper's cases, Table II's
  switching run on d3, any arena), resolved from :mod:`swarm_topo_ros.defaults`
  at call time;
- :mod:`.tasks` — the plan (one task per simulation) and the pure worker
  function :func:`run_task` that a process pool or a Dask cluster runs;
- :mod:`.stats` — Wilson intervals, aggregation into tables, minimum search;
- :mod:`.execute` — local process pool or ``dask.distributed``;
- :mod:`.report` — tables.md and the PNG plots.
"""
from .scenarios import SCENARIO_NAMES, StudyScenario, arena_scenario, named_scenario
from .stats import aggregate, find_minimum, wilson_interval
from .tasks import AXES, SimTask, StudyPlan, make_plan, run_task

__all__ = ["AXES", "SCENARIO_NAMES", "SimTask", "StudyScenario", "StudyPlan", "aggregate", "arena_scenario",
           "find_minimum", "make_plan", "named_scenario", "run_task", "wilson_interval"]
