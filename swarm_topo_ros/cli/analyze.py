"""``swarm-topo analyze BAG --out DIR``: the topology pipeline offline on a recorded bag (no DDS)."""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.cli.common import add_topology_args, bad_input, topology_params, warn_short_bag
from swarm_topo_ros.defaults import ROS, TopologyParams
from swarm_topo_ros.jsonio import write_json
from swarm_topo_ros.protocol.barcode_schedule import BarcodeScheduler
from swarm_topo_ros.protocol.estimator import InProcessEstimator
from swarm_topo_ros.timebase import TIME_TOL, stamp_to_seconds
from swarm_topo_ros.topology.agent_groups import run_labels


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("analyze", help="run the topology pipeline offline on a recorded bag",
                       description="Read the encounter tags of a rosbag2 bag (/encounter_tags, or every "
                                   "/encounter_tags/shard_K of a sharded run; duplicates, other "
                                   "topics and any order are fine), run the encounter-complex pipeline on the "
                                   "window ending at --t-end and, if the bag holds /controller/phase messages, "
                                   "once per controller phase over that phase's window [max(t_start, t_end - "
                                   "window), t_end] (as the base station's phase-end barcodes). Writes "
                                   "DIR/summary.json and DIR/topology.png (+ DIR/phase_NAME.png). No ROS "
                                   "graph is started.",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("bag", type=Path, metavar="BAG", help="bag directory (a killed recorder's bag is read as far "
                                                         "as it is intact)")
    add_topology_args(p)
    p.add_argument("--min-persistence-fraction", type=v.fraction, default=None,
                   help="persistent bar: length >= this x filtration end (default from defaults.TOPOLOGY)")
    p.add_argument("--t-end", type=v.sim_duration, default=None,
                   help="end of the overall window, s of sim time (default: the last /swarm/status stamp, "
                        "else the last tag)")
    p.add_argument("--period", type=v.positive_finite_float, default=None,
                   help="also estimate every PERIOD s of sim time up to t_end (the base station's periodic "
                        "barcodes)")
    p.add_argument("--seed", type=v.nonnegative_int, default=0,
                   help="seed of the witness subsample and the first landmark, >= 0")
    p.add_argument("--no-figures", action="store_true", help="write summary.json only")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def compact(est) -> dict:
    """The JSON-native facts of an estimate that a barcode carries (no distance matrices)."""
    d = est.to_dict()
    return {"betti": d["betti"], "description": d["description"],
            "intervals": {"0": d["barcode"]["h0"], "1": d["barcode"]["h1"]},
            "threshold": d["threshold"], "filtration_end": d["filtration_end"], "window": d["window"],
            "n_events_window": d["n_events_window"], "n_events_used": d["n_events_used"],
            "n_landmarks": d["n_landmarks"], "nu": d["nu"], "covering_radius": d["covering_radius"],
            "verdict": d["verdict"], "confidence": d["confidence"], "reasons": d["reasons"],
            "timings": d["timings"]}


def bag_scheduler(phases, period: float, params: TopologyParams) -> BarcodeScheduler:
    """The base station's barcode schedule after the bag's controller phase messages (in receive order)."""
    scheduler = BarcodeScheduler(period, params)
    for m in phases:
        scheduler.on_phase(int(m.index), m.name, m.motion, float(m.t_start), float(m.t_end), bool(m.finished),
                           stamp_to_seconds(m.header.stamp.sec, m.header.stamp.nanosec))
    return scheduler


def phase_windows(scheduler: BarcodeScheduler, t_last: float) -> list[dict]:
    """One window per controller phase of ``scheduler`` (:func:`bag_scheduler`).

    Each phase ends as the base station takes it (:class:`~swarm_topo_ros.protocol.phase_log.PhaseLog`);
    a phase never closed in the bag ends at ``min(t_end, t_last)`` (``closed`` false: the base station
    published no phase-end barcode for it).  Each window is the phase-end barcode's
    (:meth:`~swarm_topo_ros.protocol.barcode_schedule.BarcodeScheduler.phase_end_job`).
    """
    out = []
    for ph in scheduler.phases.phases:
        job = scheduler.phase_end_job(ph if ph.closed else dataclasses.replace(ph, end=min(ph.t_end, t_last)))
        out.append({"index": ph.index, "name": ph.name, "motion": ph.motion, "t_start": ph.t_start,
                    "t_end": ph.t_end, "closed": ph.closed, "end": job.t_end, "t0": job.t0, "job": job})
    return out


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.bag import BagError, bag_shortfall, open_bag, read_events, read_phases, read_statuses, read_tags

    params = topology_params(args)
    if args.min_persistence_fraction is not None:
        params = dataclasses.replace(params, min_persistence_fraction=args.min_persistence_fraction)
    from swarm_topo_ros.topology.pipeline import estimate

    tic = time.perf_counter()
    try:
        bag = open_bag(args.bag)
        tag_stamps = read_tags(bag)[0]
        n_tags = int(tag_stamps.size)
        events = read_events(bag)
        statuses = read_statuses(bag)
        phases = read_phases(bag)
    except BagError as exc:
        bad_input(str(exc))
    read_s = time.perf_counter() - tic
    last_status = max(statuses, key=lambda m: (m.stamp.sec, m.stamp.nanosec)) if statuses else None
    if args.t_end is not None:
        t_end = float(args.t_end)
    elif last_status is not None:
        t_end = stamp_to_seconds(last_status.stamp.sec, last_status.stamp.nanosec)
    else:
        t_end = float(events.t.max()) if len(events) else 0.0
    args.out.mkdir(parents=True, exist_ok=True)

    tic = time.perf_counter()
    est = estimate(events, params, t_end=t_end, seed=args.seed, agent_labels=run_labels(events, t_end))
    overall_s = time.perf_counter() - tic
    figures = []
    if not args.no_figures:
        from swarm_topo_ros.topology.plots import plot_estimate

        plot_estimate(est, args.out / "topology.png", title=f"{bag.path.name}: window ending {t_end:g} s")
        figures.append("topology.png")

    per_phase = []
    estimator = InProcessEstimator()  # the base station's estimate of each job, with the run's agent groups
    scheduler = bag_scheduler(phases, args.period or ROS.barcode_period, params)
    windows = phase_windows(scheduler, t_end)
    for ph in windows:
        job = ph["job"]
        tic = time.perf_counter()
        e = estimator.estimate(events, job, params, args.seed, run_labels(events, job.t_end))
        entry = {"index": ph["index"], "name": ph["name"], "motion": ph["motion"], "t_start": ph["t_start"],
                 "t_end": ph["end"], "closed": ph["closed"], **compact(e), "estimate_s": time.perf_counter() - tic}
        if not args.no_figures:
            from swarm_topo_ros.topology.plots import plot_estimate

            name = f"phase_{ph['index']}_{ph['name']}.png"
            plot_estimate(e, args.out / name, title=f"phase {ph['name']} ({ph['motion']}) "
                                                    f"[{ph['t0']:g}, {ph['end']:g}] s")
            figures.append(name)
        per_phase.append(entry)

    periodic = []
    if args.period:
        # the base station's periodic barcodes, with every phase of the bag known
        k = 1
        while k * args.period <= t_end + TIME_TOL:
            job = scheduler.periodic_job(round(k * args.period, 9))
            periodic.append({"t_end": job.t_end, **compact(estimator.estimate(
                events, job, params, args.seed, run_labels(events, job.t_end)))})
            k += 1

    short = bag_shortfall(bag, tag_stamps, statuses)
    summary = {
        "bag": str(bag.path), "bag_complete": bag.complete, "bag_problems": bag.problems,
        "n_tags": n_tags, "n_events": len(events),
        "sim_time": [float(events.t.min()) if len(events) else None, float(events.t.max()) if len(events) else None],
        "last_status": None if last_status is None else {
            "stamp": stamp_to_seconds(last_status.stamp.sec, last_status.stamp.nanosec),
            "tags_published": int(last_status.tags_published), "n_agents": int(last_status.n_agents)},
        "lossless": None if short is None else short.missing == 0,
        "tags_missing": None if short is None else short.missing,
        "t_end": t_end, "seed": args.seed, "parameters": dataclasses.asdict(params),
        **compact(est),
        "phases": per_phase,
        "periodic": periodic,
        "figures": figures,
        "timings": {"read_s": read_s, "estimate_s": overall_s},
    }
    write_json(args.out / "summary.json", summary)
    print(f"{bag.path}: {n_tags} tags -> {len(events)} events; window ending {t_end:g} s: betti {est.betti} "
          f"({est.description}) [read {read_s:.2f} s, estimate {overall_s:.2f} s]")
    for ph in per_phase:
        print(f"  phase {ph['name']} ({ph['motion']}) [{ph['window'][0]:g}, {ph['window'][1]:g}] s: betti "
              f"{tuple(ph['betti'])}{'' if ph['closed'] else ' (phase not closed in the bag)'}")
    if not bag.complete:
        print(f"  note: bag incomplete ({'; '.join(bag.problems)}); 'swarm-topo bag-repair {bag.path}' fixes it")
    if short is not None and short.missing:
        warn_short_bag(short)
    print(f"-> {args.out}/summary.json")
    return 0
