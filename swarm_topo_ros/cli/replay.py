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
from swarm_topo_ros.cli.common import add_topology_args, bad_input, topology_params, warn_short_bag
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.jsonio import write_json
from swarm_topo_ros.protocol.tag_shards import shards_in
from swarm_topo_ros.timebase import ns_to_seconds

#: Messages the player may be ahead of the base station, per topic.
MAX_IN_FLIGHT = {"tags": 2000, "status": 50}
#: Wall s without a new barcode (and the station idle) after which the replay is over.
QUIET_S = 1.0


def add_parser(sub: argparse._SubParsersAction) -> None:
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
    p.add_argument("--tag-key", type=Path, default=None, metavar="FILE",
                   help="check every tag's MAC with this key (DIR/tag.key of a run with --tag-auth); tags whose "
                        "MAC does not check are refused as 'not authenticated', as in the run")
    p.add_argument("--timeout", type=v.wall_timeout, default=600.0, help="give up after this many wall s")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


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


def _station_parameters(params, args: argparse.Namespace, tag_shards: int = 1) -> list:
    """The base station's parameter overrides: the topology options, ``--seed``, ``--barcode-period``,
    ``--tag-key`` and the bag's tag shards."""
    from rclpy.parameter import Parameter

    window = math.inf if params.window is None else float(params.window)
    return [Parameter("n_events", Parameter.Type.INTEGER, params.n_events),
            Parameter("n_landmarks", Parameter.Type.INTEGER, params.n_landmarks),
            Parameter("nu", Parameter.Type.INTEGER, params.nu),
            Parameter("window", Parameter.Type.DOUBLE, window),
            Parameter("min_persistence_fraction", Parameter.Type.DOUBLE, params.min_persistence_fraction),
            Parameter("walk_metric_motions", Parameter.Type.STRING, ",".join(params.walk_metric_motions)),
            Parameter("seed", Parameter.Type.INTEGER, args.seed),
            Parameter("barcode_period", Parameter.Type.DOUBLE, float(args.barcode_period)),
            Parameter("tag_shards", Parameter.Type.INTEGER, int(tag_shards))] + (
        [Parameter("tag_key_file", Parameter.Type.STRING, str(args.tag_key))] if args.tag_key else [])


class _Spinner:
    """Spins the executor until a condition holds; SystemExit naming what was awaited past the deadline."""

    def __init__(self, executor, timeout_s: float) -> None:
        self.executor, self.timeout_s = executor, timeout_s
        self.deadline = time.monotonic() + timeout_s

    def check(self, what: str) -> None:
        if time.monotonic() > self.deadline:
            raise SystemExit(f"swarm-topo: replay timed out ({self.timeout_s:g} s) {what}")

    def until(self, pred, what: str) -> None:
        while not pred():
            self.check(what)
            self.executor.spin_once(timeout_sec=0.01)


def _play(spin: _Spinner, station, player, messages: list, rate: float | None) -> dict[str, int]:
    """Publish ``messages`` (``(topic, log_ns, cdr)``) in order, paced by ``rate`` (None: as fast as taken).

    The player is never more than :data:`MAX_IN_FLIGHT` messages ahead of what the station has taken,
    and each phase is taken before the next is sent (its history is 1).  Returns the messages sent.
    """
    kind = {ROS.status_topic: "status", ROS.phase_topic: "phase"} | {t: "tags" for t in player.tag_topics}
    sent = {"tags": 0, "status": 0, "phase": 0}
    tic = time.perf_counter()
    t_log0 = messages[0][1] if messages else 0
    for topic, log_ns, data in messages:
        if rate:
            due = tic + ns_to_seconds(log_ns - t_log0) / rate
            while time.perf_counter() < due:
                spin.executor.spin_once(timeout_sec=min(0.01, max(0.0, due - time.perf_counter())))
        k = kind.get(topic)
        if k == "phase":
            spin.until(lambda: station.taken()["phase"] >= sent["phase"], "(phases)")
        elif k is not None:
            spin.until(lambda k=k: sent[k] - station.taken()[k] < MAX_IN_FLIGHT[k],
                       "(tags)" if k == "tags" else "(statuses)")
        if k is not None:
            sent[k] += 1
        player.play(topic, data)
        spin.executor.spin_once(timeout_sec=0.0)
    spin.until(lambda: all(station.taken()[k] >= n for k, n in sent.items()), "waiting for the last messages")
    return sent


def _wait_for_barcodes(spin: _Spinner, station, player) -> None:
    """Until the station's worker is idle and no barcode has come for :data:`QUIET_S` wall s."""
    quiet = time.monotonic()
    n = -1
    while time.monotonic() - quiet < QUIET_S:
        spin.check("waiting for barcodes")
        station.wait_idle(timeout=0.2)
        spin.executor.spin_once(timeout_sec=0.05)
        if len(player.barcodes) != n or not station.wait_idle(timeout=0.0):
            n, quiet = len(player.barcodes), time.monotonic()


def _replay(messages: list, topics: list[str], tag_topics: list[str], params, args: argparse.Namespace,
            domain: int) -> dict:
    """Run the station and the player on their own context; the replayed barcodes (dicts) and the counts."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    from swarm_topo_ros.nodes.bag_player import BagPlayer, CountingBaseStation
    from swarm_topo_ros.nodes.convert import barcode_to_dict

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    station = None
    try:
        shards = shards_in(tag_topics)
        station = CountingBaseStation(context=ctx, parameter_overrides=_station_parameters(params, args, shards))
        player = BagPlayer(context=ctx, tag_topics=tag_topics)
        executor = EventsExecutor(context=ctx)
        executor.add_node(station)
        executor.add_node(player)
        spin = _Spinner(executor, args.timeout)
        # every publisher matched by the station before the first message (volatile topics)
        spin.until(lambda: player.matched(topics), "waiting for the base station to subscribe")
        tic = time.perf_counter()
        sent = _play(spin, station, player, messages, args.rate)
        publish_s = time.perf_counter() - tic
        _wait_for_barcodes(spin, station, player)
        return {"sent": sent, "publish_s": publish_s, "wall_s": time.perf_counter() - tic,
                "barcodes": [barcode_to_dict(m) for m in player.barcodes],
                "stats": {"tags_received": station.tags_received, "tags_dropped": station.tags_dropped,
                          "tags_admitted": station.tags_admitted, "tags_rejected": station.tags_rejected,
                          "confirmed_s": station.tracker.confirmed, "missing": station.tracker.missing}}
    finally:
        if station is not None:
            station.destroy_node()
        rclpy.try_shutdown(context=ctx)


def older_barcode_definition(bag) -> str | None:
    """Why the bag's recorded barcodes cannot be read with today's ``Barcode`` (None: they can, or there are
    none): a bag recorded before a field was added carries another type hash, and its bytes do not parse."""
    from swarm_topo_ros.bag.types import BARCODE_TYPE, type_hash

    topic = bag.topics.get(ROS.barcode_topic)
    if topic is None or topic.type != BARCODE_TYPE or not topic.type_hash:
        return None
    now = type_hash(BARCODE_TYPE)
    if topic.type_hash == now:
        return None
    return (f"the bag's barcodes were recorded with another {BARCODE_TYPE} definition ({topic.type_hash}, "
            f"today {now}): replayed, not compared with them")


def _recorded_barcodes(bag) -> list[dict]:
    """The barcodes recorded in the bag during the run, as dicts ([] if it has none or they are of an older
    definition: :func:`older_barcode_definition`, printed)."""
    import sys

    from rclpy.serialization import deserialize_message

    from swarm_topo_msgs.msg import Barcode
    from swarm_topo_ros.bag.types import BARCODE_TYPE
    from swarm_topo_ros.nodes.convert import barcode_to_dict

    if ROS.barcode_topic not in bag.topics or bag.topics[ROS.barcode_topic].type != BARCODE_TYPE:
        return []
    older = older_barcode_definition(bag)
    if older is not None:
        print(f"note: {older}", file=sys.stderr)
        return []
    return [barcode_to_dict(deserialize_message(d, Barcode)) for _t, _ts, d in bag.messages([ROS.barcode_topic])]


def _print_report(bag, r: dict, cmp: dict | None, out: Path) -> None:
    sent, stats = r["sent"], r["stats"]
    print(f"{bag.path}: replayed {sent['tags']} tags, {sent['status']} statuses, {sent['phase']} phases in "
          f"{r['publish_s']:.2f} s -> {len(r['barcodes'])} barcodes (confirmed up to {stats['confirmed_s']} s)")
    for d in r["barcodes"]:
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
    print(f"-> {out}/summary.json")


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.bag import bag_shortfall, open_bag
    from swarm_topo_ros.bag.compare import compare_barcodes
    from swarm_topo_ros.bag.types import TAG_TYPE

    try:
        bag = open_bag(args.bag)
        tag_topics = bag.require_tags(TAG_TYPE)
        shards_in(tag_topics)
        short = bag_shortfall(bag)
    except ValueError as exc:  # a BagError, or the tags of two runs (shards_in)
        bad_input(str(exc))
    if args.tag_key is not None:
        from swarm_topo_ros.protocol.tag_auth import TagKeyError, load_key

        try:
            load_key(args.tag_key)
        except TagKeyError as exc:
            bad_input(f"--tag-key: {exc}")
    if short is not None and short.missing:
        # the replayed base station then confirms (and computes barcodes) only up to the first gap
        warn_short_bag(short)
    params = topology_params(args)
    if args.min_persistence_fraction is not None:
        params = dataclasses.replace(params, min_persistence_fraction=args.min_persistence_fraction)
    domain = args.domain_id if args.domain_id is not None else _env_domain_id()
    from swarm_topo_ros.nodes.bag_player import PLAYED_TOPICS

    topics = tag_topics + [t for t in PLAYED_TOPICS if t in bag.topics]
    r = _replay(list(bag.messages(topics)), topics, tag_topics, params, args, domain)

    recorded = _recorded_barcodes(bag)
    cmp = compare_barcodes(recorded, r["barcodes"]) if recorded else None
    args.out.mkdir(parents=True, exist_ok=True)
    summary = {"bag": str(bag.path), "bag_complete": bag.complete, "bag_truncated": bag.truncated,
               "bag_problems": list(bag.problems), "tags_missing": None if short is None else short.missing,
               "domain_id": domain, "pace": f"rate {args.rate}" if args.rate else "fast",
               "messages_published": r["sent"], "publish_wall_s": r["publish_s"], "wall_s": r["wall_s"],
               "base_station": {**r["stats"], "parameters": dataclasses.asdict(params), "seed": args.seed,
                                "barcode_period": args.barcode_period},
               "barcodes": r["barcodes"], "recorded_barcodes": len(recorded), "comparison": cmp}
    write_json(args.out / "summary.json", summary)
    _print_report(bag, r, cmp, args.out)
    return 0 if cmp is None or cmp["match"] else 1
