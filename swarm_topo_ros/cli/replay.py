"""``swarm-topo replay BAG --out DIR``: a recorded run through ROS into a fresh base station; its barcodes.

The bag's ``/encounter_tags``, ``/swarm/status``, ``/clock`` and
``/controller/phase`` messages are published (serialized, untouched) in the
recorder's receive order on a ROS domain of their own, into a base station
started in this process (same node, same parameters as in a run).  Every
``/barcodes`` message it publishes is taken from DDS and written to
DIR/summary.json.  If the bag also holds the barcodes published during the
recorded run, they are compared exactly (window, betti, intervals) and the
verdict is printed and written (exit 1 on a mismatch).

Pacing: ``--fast`` (default) as fast as the base station takes the
messages; ``--rate X`` at X times the recorded wall-clock pace.  Either way
the player never runs more than a bounded number of messages ahead of what
the base station has taken, so nothing is lost to a full DDS history (and
each phase message is taken before the next one is sent: its history is 1).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import time
from pathlib import Path

from swarm_topo_ros.cli import validate as v
from swarm_topo_ros.cli.common import bad_input, write_json
from swarm_topo_ros.cli.estimate import add_topology_args, topology_params
from swarm_topo_ros.defaults import ROS

#: Messages the player may be ahead of the base station, per topic.
MAX_IN_FLIGHT = {"tags": 2000, "status": 50}


def add_parser(sub) -> None:
    p = sub.add_parser("replay", help="replay a bag through ROS into a base station and write its barcodes",
                       description=__doc__.split("\n\n", 1)[1],
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("bag", type=Path, metavar="BAG", help="bag directory")
    pace = p.add_mutually_exclusive_group()
    pace.add_argument("--fast", action="store_true", help="as fast as the base station takes them (default)")
    pace.add_argument("--rate", type=v.positive_finite_float, default=None, help="X times the recorded pace")
    p.add_argument("--domain-id", type=v.domain_id, default=None,
                   help="ROS domain of the replay, 0..232 (default: $ROS_DOMAIN_ID, else 0); use one no live "
                        "run uses")
    add_topology_args(p)
    p.add_argument("--min-persistence-fraction", type=v.fraction, default=None,
                   help="persistent bar: length >= this x filtration end (default from defaults.TOPOLOGY)")
    p.add_argument("--barcode-period", type=v.positive_finite_float, default=ROS.barcode_period,
                   help="s of sim time")
    p.add_argument("--seed", type=v.nonnegative_int, default=0, help="seed of the base station's estimates, >= 0")
    p.add_argument("--timeout", type=v.positive_finite_float, default=600.0, help="give up after this many wall s")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def barcode_key(d: dict) -> tuple:
    """What must be identical between two runs' barcodes: window, phase-end flag, betti, verdict, intervals."""
    return (tuple(d["window"]), d["phase_end"], tuple(d["betti"]), d.get("verdict", ""),
            tuple(map(tuple, d["barcode"]["h0"])), tuple(map(tuple, d["barcode"]["h1"])))


def compare_barcodes(recorded: list[dict], replayed: list[dict]) -> dict:
    """Match barcodes by (window, phase_end); report those missing, extra or different."""
    def index(items):
        out = {}
        for d in items:
            out[(tuple(d["window"]), d["phase_end"])] = barcode_key(d)
        return out

    a, b = index(recorded), index(replayed)
    different = [list(k[0]) + [k[1]] for k in a if k in b and a[k] != b[k]]
    return {"recorded": len(a), "replayed": len(b), "identical": sum(1 for k in a if k in b and a[k] == b[k]),
            "different": different, "missing_in_replay": [list(k[0]) + [k[1]] for k in a if k not in b],
            "extra_in_replay": [list(k[0]) + [k[1]] for k in b if k not in a],
            "match": bool(a) and a == b}


def _why_different(bag) -> str:
    """What the verdict DIFFERENT owes to a truncated bag ('' for a complete one)."""
    if bag.truncated:
        return ("; the bag is TRUNCATED (its recorder was killed before closing it): messages lost at the cut "
                "may have fed the recorded barcodes, which the replay then cannot reproduce")
    if not bag.complete:
        return f"; the bag is incomplete ({'; '.join(bag.problems)})"
    return ""


def _env_domain_id() -> int:
    """``$ROS_DOMAIN_ID`` (0 if unset); exit 2 naming it if it is not a domain id."""
    text = os.environ.get("ROS_DOMAIN_ID", "") or "0"
    try:
        return v.domain_id(text)
    except argparse.ArgumentTypeError as exc:
        bad_input(f"ROS_DOMAIN_ID in the environment {exc} (or give --domain-id)")


def run(args) -> int:
    from swarm_topo_ros.bag import BagError, open_bag
    from swarm_topo_ros.bag.reader import CLOCK_TOPIC, STATUS_TOPIC
    from swarm_topo_ros.bag.types import BARCODE_TYPE, TAG_TYPE

    try:
        bag = open_bag(args.bag)
        bag.require(ROS.tag_topic, TAG_TYPE)
    except BagError as exc:
        bad_input(str(exc))
    params = topology_params(args)
    if args.min_persistence_fraction is not None:
        params = dataclasses.replace(params, min_persistence_fraction=args.min_persistence_fraction)
    domain = args.domain_id if args.domain_id is not None else _env_domain_id()
    topics = [t for t in (ROS.tag_topic, STATUS_TOPIC, CLOCK_TOPIC, ROS.phase_topic) if t in bag.topics]
    messages = list(bag.messages(topics))

    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.parameter import Parameter
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from swarm_topo_msgs.msg import Barcode, ControllerPhase, EncounterTag, SwarmStatus

    from swarm_topo_ros.nodes.base_station import BaseStationNode
    from swarm_topo_ros.nodes.convert import barcode_to_dict
    from swarm_topo_ros.nodes.qos import barcode_qos, clock_qos, phase_qos, status_qos, tag_qos

    class CountingStation(BaseStationNode):
        """The base station, counting what it has taken (for the player's flow control)."""

        statuses_taken = 0
        phases_taken = 0

        def _on_status(self, msg):
            super()._on_status(msg)
            self.statuses_taken += 1

        def _on_phase(self, msg):
            super()._on_phase(msg)
            self.phases_taken += 1

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    station = None
    try:
        window = math.inf if params.window is None else float(params.window)
        station = CountingStation(context=ctx, parameter_overrides=[
            Parameter("n_events", Parameter.Type.INTEGER, params.n_events),
            Parameter("n_landmarks", Parameter.Type.INTEGER, params.n_landmarks),
            Parameter("nu", Parameter.Type.INTEGER, params.nu),
            Parameter("window", Parameter.Type.DOUBLE, window),
            Parameter("min_persistence_fraction", Parameter.Type.DOUBLE, params.min_persistence_fraction),
            Parameter("seed", Parameter.Type.INTEGER, args.seed),
            Parameter("barcode_period", Parameter.Type.DOUBLE, float(args.barcode_period)),
        ])
        player = rclpy.create_node("bag_player", context=ctx, start_parameter_services=False)
        pubs = {ROS.tag_topic: player.create_publisher(EncounterTag, ROS.tag_topic, tag_qos()),
                STATUS_TOPIC: player.create_publisher(SwarmStatus, STATUS_TOPIC, status_qos()),
                CLOCK_TOPIC: player.create_publisher(Clock, CLOCK_TOPIC, clock_qos()),
                ROS.phase_topic: player.create_publisher(ControllerPhase, ROS.phase_topic, phase_qos())}
        got: list = []
        player.create_subscription(Barcode, ROS.barcode_topic, got.append, barcode_qos())
        executor = EventsExecutor(context=ctx)
        executor.add_node(station)
        executor.add_node(player)
        deadline = time.monotonic() + args.timeout

        def spin_until(pred, what: str) -> None:
            while not pred():
                if time.monotonic() > deadline:
                    raise SystemExit(f"swarm-topo: replay timed out ({args.timeout:g} s) {what}")
                executor.spin_once(timeout_sec=0.01)

        # every publisher matched by the station before the first message (volatile topics)
        spin_until(lambda: all(pubs[t].get_subscription_count() >= 1 for t in topics if t != CLOCK_TOPIC),
                   "waiting for the base station to subscribe")
        sent = {"tags": 0, "status": 0, "phase": 0}
        tic = time.perf_counter()
        t_log0 = messages[0][1] if messages else 0
        for topic, log_ns, data in messages:
            if args.rate:
                due = tic + (log_ns - t_log0) / 1e9 / args.rate
                while time.perf_counter() < due:
                    executor.spin_once(timeout_sec=min(0.01, max(0.0, due - time.perf_counter())))
            if topic == ROS.tag_topic:
                spin_until(lambda: sent["tags"] - station.tags_received < MAX_IN_FLIGHT["tags"], "(tags)")
                sent["tags"] += 1
            elif topic == STATUS_TOPIC:
                spin_until(lambda: sent["status"] - station.statuses_taken < MAX_IN_FLIGHT["status"], "(statuses)")
                sent["status"] += 1
            elif topic == ROS.phase_topic:
                spin_until(lambda: station.phases_taken >= sent["phase"], "(phases)")
                sent["phase"] += 1
            pubs[topic].publish(data)  # serialized bytes, as recorded
            executor.spin_once(timeout_sec=0.0)
        spin_until(lambda: station.tags_received >= sent["tags"] and station.statuses_taken >= sent["status"]
                   and station.phases_taken >= sent["phase"], "waiting for the last messages")
        publish_s = time.perf_counter() - tic
        # barcodes: wait for the station's worker, then until none has come for a while
        quiet = time.monotonic()
        n = -1
        while time.monotonic() - quiet < 1.0:
            if time.monotonic() > deadline:
                raise SystemExit(f"swarm-topo: replay timed out ({args.timeout:g} s) waiting for barcodes")
            station.wait_idle(timeout=0.2)
            executor.spin_once(timeout_sec=0.05)
            if len(got) != n or station._jobs.unfinished_tasks:
                n, quiet = len(got), time.monotonic()
        wall = time.perf_counter() - tic
        replayed = [barcode_to_dict(m) for m in got]
        stats = {"tags_received": station.tags_received, "tags_dropped": station.tags_dropped,
                 "tags_admitted": station.tags_admitted, "tags_rejected": station.tags_rejected,
                 "confirmed_s": station.tracker.confirmed, "missing": station.tracker.missing}
    finally:
        if station is not None:
            station.destroy_node()
        rclpy.try_shutdown(context=ctx)

    recorded = []
    if ROS.barcode_topic in bag.topics and bag.topics[ROS.barcode_topic].type == BARCODE_TYPE:
        recorded = [barcode_to_dict(deserialize_message(d, Barcode)) for _t, _ts, d in bag.messages([ROS.barcode_topic])]
    cmp = compare_barcodes(recorded, replayed) if recorded else None
    args.out.mkdir(parents=True, exist_ok=True)
    summary = {"bag": str(bag.path), "bag_complete": bag.complete, "bag_truncated": bag.truncated,
               "bag_problems": list(bag.problems),
               "domain_id": domain, "pace": f"rate {args.rate}" if args.rate else "fast",
               "messages_published": sent, "publish_wall_s": publish_s, "wall_s": wall,
               "base_station": {**stats, "parameters": dataclasses.asdict(params), "seed": args.seed,
                                "barcode_period": args.barcode_period},
               "barcodes": replayed, "recorded_barcodes": len(recorded), "comparison": cmp}
    write_json(args.out / "summary.json", summary)
    print(f"{bag.path}: replayed {sent['tags']} tags, {sent['status']} statuses, {sent['phase']} phases in "
          f"{publish_s:.2f} s -> {len(replayed)} barcodes (confirmed up to {stats['confirmed_s']} s)")
    for d in replayed:
        print(f"  [{d['window'][0]:g}, {d['window'][1]:g}] s{' phase ' + d['phase'] + ' end' if d['phase_end'] else ''}"
              f": betti {tuple(d['betti'])}")
    if cmp is not None:
        verdict = "IDENTICAL to" if cmp["match"] else "DIFFERENT from"
        print(f"  {verdict} the {cmp['recorded']} barcodes recorded in the bag ({cmp['identical']} identical, "
              f"{len(cmp['different'])} different, {len(cmp['missing_in_replay'])} missing, "
              f"{len(cmp['extra_in_replay'])} extra)" + ("" if cmp["match"] else _why_different(bag)))
    if not bag.complete:
        print(f"  note: the bag is {'truncated' if bag.truncated else 'incomplete'} ({'; '.join(bag.problems)}); "
              "only its intact messages were replayed")
    print(f"-> {args.out}/summary.json")
    return 0 if cmp is None or cmp["match"] else 1
