"""Benchmark of the ROS graph: biobot creation, emulator speed, base-station tag ingestion.

Run:  .venv/bin/python bench/bench_ros_graph.py [--duration 400] [--agents 250] [--parts A,B,C,D,E,F,G]
          [--repeat 3] [--runs 1] [--no-local-endpoints]

--no-local-endpoints: this process's participants match no endpoint of their own (the profile the
launcher gives its children, ``swarm_topo_ros/fastdds_profile.py``), unless a profile file is configured;
not with C and F (their base station reads tags from this process).

A  creation of 250 biobot nodes in the emulator: as the emulator makes them (six parameter services, no type
   description service, no rosout), with rclpy's type description service too (the stock node, before
   issue 12), without parameter services; best of --repeat (each in a fresh context)
B  emulator alone in-process (d3, 250 biobots): sim s per wall s
C  emulator + base station in ONE process / executor: sim s per wall s, lossless check
D  emulator in-process + base station in its own process (min_tag_subscribers=1):
   sim s per wall s, until the base station's barcode for t = duration (lossless by the protocol)
E  base-station ingestion: 250 publisher nodes in this process push M tags as fast as they can, then a
   status; the base station (own process) publishes the barcode for T = 10 s once it has all of them:
   tags / (wall time from the first tag to that barcode), with and without the reader profile.
F  base-station ingestion in ONE process: 250 publisher nodes + base station in one executor.
G  Table II through the launcher (``swarm-topo run --scenario switching``, separate processes, seed 0,
   --arena, --agents, --duration (Table II scaled to it), --tag-shards, --runs runs): start-up stages,
   stepping wall time, barcode latency, wall time, real-time factor, tags, CPU s and peak memory per
   process (the run's summary.json fields)

Prints one JSON line per measurement.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

import rclpy
from builtin_interfaces.msg import Time
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from swarm_topo_msgs.msg import Barcode, EncounterTag, SwarmStatus
from swarm_topo_ros.defaults import ROS
from swarm_topo_ros.fastdds_profile import NO_PROFILE_ENV
from swarm_topo_ros.nodes.base_station import BaseStationNode
from swarm_topo_ros.nodes.emulator import EmulatorNode
from swarm_topo_ros.nodes.qos import barcode_qos, status_qos, tag_qos

DOMAIN = 60 + os.getpid() % 30
LOG_DIR = os.environ.get("BENCH_LOG_DIR", "/tmp/bench_ros_graph_logs")
os.makedirs(LOG_DIR, exist_ok=True)


def out(**kw) -> None:
    print(json.dumps(kw), flush=True)


def new_context() -> rclpy.Context:
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=DOMAIN)
    return ctx


def emulator(ctx, args, **extra) -> EmulatorNode:
    params = dict(arena=args.arena, agents=args.agents, duration=args.duration, seed=0, log_period=100.0, **extra)
    return EmulatorNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])


def part_a(args) -> None:
    for services, type_description in ((True, False), (True, True), (False, False)):
        runs, cpu = [], []
        for _ in range(args.repeat):
            ctx = new_context()
            cpu0 = time.process_time()  # every thread of this process (Fast DDS's too): less load-sensitive than wall
            emu = EmulatorNode(context=ctx, biobot_parameter_services=services,
                               biobot_type_description_service=type_description, parameter_overrides=[
                                   Parameter("arena", value=args.arena), Parameter("agents", value=args.agents)])
            cpu.append(time.process_time() - cpu0)
            runs.append(emu.biobot_creation_s)
            endpoints = {"services": len(list(emu.biobots[0].services)),
                         "publishers": len(list(emu.biobots[0].publishers))}
            emu.destroy_node()
            rclpy.try_shutdown(context=ctx)
        out(part="A", what="biobot node creation", agents=args.agents, parameter_services=services,
            type_description_service=type_description, endpoints_per_biobot=endpoints,
            seconds_best=round(min(runs), 2), seconds_all=[round(x, 2) for x in runs],
            cpu_s_best=round(min(cpu), 2), cpu_s_all=[round(x, 2) for x in cpu])


def part_b(args) -> None:
    ctx = new_context()
    emu = emulator(ctx, args)
    ex = EventsExecutor(context=ctx)
    for n in emu.all_nodes():
        ex.add_node(n)
    tic = time.perf_counter()
    emu.run(ex, flush_timeout=0.0)
    wall = time.perf_counter() - tic
    out(part="B", what="emulator alone, in-process", arena=args.arena, agents=args.agents, sim_s=emu.t,
        wall_s=round(wall, 2), sim_per_wall=round(emu.t / wall, 1), tags=emu.tags_published,
        tags_per_wall_s=round(emu.tags_published / wall))
    emu.destroy_node()
    rclpy.try_shutdown(context=ctx)


def part_c(args) -> None:
    ctx = new_context()
    emu = emulator(ctx, args, min_tag_subscribers=1)
    bs = BaseStationNode(context=ctx)
    ex = EventsExecutor(context=ctx)
    for n in [*emu.all_nodes(), bs]:
        ex.add_node(n)
    tic = time.perf_counter()
    emu.run(ex)
    while bs.tracker.confirmed != emu.t and time.perf_counter() - tic < 600:
        ex.spin_once(timeout_sec=0.05)
    bs.wait_idle(120)
    wall = time.perf_counter() - tic
    out(part="C", what="emulator + base station, one process", arena=args.arena, agents=args.agents,
        sim_s=emu.t, wall_s=round(wall, 2), sim_per_wall=round(emu.t / wall, 1), tags_published=emu.tags_published,
        tags_received=bs.tags_received, barcodes=len(bs.barcodes),
        betti=[[b.window_end, list(b.betti)] for b in list(bs.barcodes)[-3:]])
    bs.destroy_node()
    emu.destroy_node()
    rclpy.try_shutdown(context=ctx)


def base_station_process(extra_env: dict | None = None, **params) -> subprocess.Popen:
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN), **(extra_env or {}))
    cmd = [sys.executable, "-m", "swarm_topo_ros.nodes.base_station", "--ros-args"]
    for k, v in params.items():
        cmd += ["-p", f"{k}:={v}"]
    log = open(os.path.join(LOG_DIR, f"base_station_{len(os.listdir(LOG_DIR))}.log"), "w")
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)


def stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()


def part_d(args) -> None:
    for max_lead in (math.inf, 2 * ROS.barcode_period):
        proc = base_station_process()
        ctx = new_context()
        emu = emulator(ctx, args, min_tag_subscribers=1, max_lead=max_lead)
        got: list[Barcode] = []
        emu.create_subscription(Barcode, ROS.barcode_topic, got.append, barcode_qos())
        ex = EventsExecutor(context=ctx)
        for n in emu.all_nodes():
            ex.add_node(n)
        tic = time.perf_counter()
        emu.run(ex, flush_timeout=30.0)
        t_emu = time.perf_counter() - tic
        while not any(b.window_end == emu.t for b in got) and time.perf_counter() - tic < 900:
            ex.spin_once(timeout_sec=0.05)
        wall = time.perf_counter() - tic  # includes waiting for the base station to connect
        last = [b for b in got if b.window_end == emu.t]
        out(part="D", what="emulator in-process, base station own process", arena=args.arena, agents=args.agents,
            max_lead=max_lead, sim_s=emu.t, emulator_wall_s=round(t_emu, 2), wall_to_last_barcode_s=round(wall, 2),
            sim_per_wall=round(emu.t / wall, 1), tags_published=emu.tags_published,
            last_barcode_tags_received=last[0].tags_received if last else None, barcodes=len(got),
            lossless_last_barcode=bool(last))
        emu.destroy_node()
        rclpy.try_shutdown(context=ctx)
        stop(proc)


def part_e(args) -> None:
    """Cross-process ingestion: ``m`` tags from ``agents`` writers in this process into the base station process.

    Tags come in corroborated pairs (biobot i reports i -> j, biobot j reports j -> i, one stamp), as the
    emulator sends them; otherwise the base station's tag filter would hold them all.  With
    ``FASTRTPS_DEFAULT_PROFILES_FILE`` set (both processes read it) that profile is measured alone;
    without, the package's reader profile on and off.
    """
    m = args.ingest_tags - args.ingest_tags % 2
    env_profile = os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE")
    for profile in ((env_profile,) if env_profile else (True, False)):
        proc = base_station_process({} if profile else {NO_PROFILE_ENV: "1"},
                                    barcode_period=10.0, window=0.5)
        ctx = new_context()
        nodes = [Node(f"pub_{i:03d}", context=ctx, enable_rosout=False, start_parameter_services=False)
                 for i in range(args.agents)]
        pubs = [n.create_publisher(EncounterTag, ROS.tag_topic, tag_qos()) for n in nodes]
        status = nodes[0].create_publisher(SwarmStatus, ROS.status_topic, status_qos())
        got: list[tuple[float, Barcode]] = []
        nodes[0].create_subscription(Barcode, ROS.barcode_topic, lambda b, got=got: got.append((time.perf_counter(), b)),
                                     barcode_qos())
        ex = EventsExecutor(context=ctx)
        for n in nodes:
            ex.add_node(n)
        end = time.perf_counter() + 60
        while time.perf_counter() < end and (min(p.get_subscription_count() for p in pubs) < 1
                                             or status.get_subscription_count() < 1):
            ex.spin_once(timeout_sec=0.05)
        n_ag = args.agents
        tic = time.perf_counter()
        for k in range(m // 2):
            t_ns = 9_000_000_000 * k // (m // 2)
            i = k % n_ag
            j = (i + 1) % n_ag
            stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
            pubs[i].publish(EncounterTag(stamp=stamp, observer=i, observed=j))
            pubs[j].publish(EncounterTag(stamp=stamp, observer=j, observed=i))
        t_pub = time.perf_counter() - tic
        status.publish(SwarmStatus(stamp=Time(sec=10), tags_published=m, n_agents=n_ag, hold_until=math.inf))
        while not got and time.perf_counter() - tic < 600:
            ex.spin_once(timeout_sec=0.05)
        if got:
            wall = got[0][0] - tic
            out(part="E", what="base station ingestion (own process)", reader_profile=profile, tags=m,
                publishers=n_ag, publish_rate=round(m / t_pub), wall_s=round(wall, 2),
                ingest_tags_per_s=round(m / wall), tags_received=got[0][1].tags_received, lossless=True)
        else:
            out(part="E", what="base station ingestion (own process)", reader_profile=profile, tags=m,
                lossless=False, note="no barcode within 600 s")
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=ctx)
        stop(proc)


def part_f(args) -> None:
    """In-process ingestion: 250 publisher nodes and the base station in one EventsExecutor.

    Tags go out in chunks of ``chunk`` per executor task (like one emulator step), so the
    executor interleaves publishing and taking; rate = tags / wall until the base station has them all.
    """
    m = args.ingest_tags
    ctx = new_context()
    bs = BaseStationNode(context=ctx, parameter_overrides=[Parameter("window", value=0.5)])
    nodes = [Node(f"pub_{i:03d}", context=ctx, enable_rosout=False, start_parameter_services=False)
             for i in range(args.agents)]
    pubs = [n.create_publisher(EncounterTag, ROS.tag_topic, tag_qos()) for n in nodes]
    ex = EventsExecutor(context=ctx)
    for n in [*nodes, bs]:
        ex.add_node(n)
    while min(p.get_subscription_count() for p in pubs) < 1:
        ex.spin_once(timeout_sec=0.05)
    n_ag, chunk = args.agents, 50
    state = {"k": 0}

    def burst() -> None:
        k0 = state["k"]
        for k in range(k0, min(m, k0 + chunk)):
            t_ns = 9_000_000_000 * k // m
            i = k % n_ag
            pubs[i].publish(EncounterTag(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), observer=i,
                                         observed=(i + 1) % n_ag))
        state["k"] = min(m, k0 + chunk)
        if state["k"] < m:
            ex.create_task(burst)

    tic = time.perf_counter()
    ex.create_task(burst)
    while bs.tags_received < m and time.perf_counter() - tic < 300:
        ex.spin_once(timeout_sec=0.05)
    wall = time.perf_counter() - tic
    out(part="F", what="base station ingestion, same process (publish + take)", tags=m, publishers=n_ag,
        received=bs.tags_received, wall_s=round(wall, 2), tags_per_s=round(bs.tags_received / wall),
        lossless=bs.tags_received == m)
    bs.destroy_node()
    for n in nodes:
        n.destroy_node()
    rclpy.try_shutdown(context=ctx)


def part_g(args) -> None:
    import tempfile
    from pathlib import Path

    from swarm_topo_ros.launch.runner import LaunchOptions, launch

    for k in range(args.runs):
        with tempfile.TemporaryDirectory(prefix="bench_ros_graph_g_") as tmp:
            load = os.getloadavg()[0]
            code = launch(LaunchOptions(out=Path(tmp) / "run", scenario="switching", seed=0, domain_id=DOMAIN,
                                        arena=args.arena, agents=args.agents, duration=args.duration,
                                        max_biobots=max(args.agents, ROS.max_graph_biobots),
                                        tag_shards=args.tag_shards, run_timeout=args.timeout,
                                        progress_period=0.0, figures=False), log=lambda _s: None)
            s = json.loads((Path(tmp) / "run" / "summary.json").read_text())
        lat = s.get("barcode_latency_s") or {}
        out(part="G", what="Table II through the launcher", run=k, exit_code=code, status=s["status"],
            load_average_at_start=round(load, 2), startup_s=s.get("startup_s"), step_wall_s=s.get("step_wall_s"),
            wall_s=round(s["wall_time_s"], 2), sim_s=s["sim_time_s"],
            x_real_time=round(s["realtime_factor"] or 0, 1),
            x_real_time_stepping=round(s["realtime_factor_stepping"] or 0, 1),
            tags_published=s["tags_published"], tags_received=s["tags_received"],
            barcode_latency_s={"median": lat.get("median"), "max": lat.get("max"), "n": lat.get("n")},
            cpu_s=s.get("cpu_s"), betti=[p["betti"] for p in s["phases"]], agents=s["agents"], arena=s["arena"],
            tag_shards=s.get("tag_shards"), memory_mb=s.get("memory_mb"), problems=s.get("problems"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arena", default="d3")
    ap.add_argument("--agents", type=int, default=250)
    ap.add_argument("--duration", type=float, default=400.0, help="sim s (B, C, D)")
    ap.add_argument("--ingest-tags", type=int, default=100_000, help="tags pushed in E")
    ap.add_argument("--parts", default="A,B,C,D,E,F,G")
    ap.add_argument("--repeat", type=int, default=3, help="runs of A per configuration")
    ap.add_argument("--runs", type=int, default=1, help="launcher runs in G")
    ap.add_argument("--tag-shards", type=int, default=None, help="G: swarm-topo run --tag-shards (default: its own)")
    ap.add_argument("--timeout", type=float, default=None, help="G: wall s for the whole run (default: the launcher's)")
    ap.add_argument("--no-local-endpoints", action="store_true",
                    help="this process matches no endpoint of its own (not with C, F)")
    args = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    profile = None
    if args.no_local_endpoints:
        if {"C", "F"} & {p.strip() for p in args.parts.split(",")}:
            ap.error("--no-local-endpoints cannot run parts C and F (their reader is in this process)")
        from swarm_topo_ros.fastdds_profile import ensure_profile

        profile = ensure_profile(ignore_local_endpoints=True)  # before the first participant
    out(what="machine", cpus=os.cpu_count(), python=sys.version.split()[0], domain=DOMAIN,
        fastdds_profile=os.environ.get("FASTRTPS_DEFAULT_PROFILES_FILE"), no_local_endpoints_profile=str(profile))
    for part in args.parts.split(","):
        {"A": part_a, "B": part_b, "C": part_c, "D": part_d, "E": part_e, "F": part_f,
         "G": part_g}[part.strip()](args)


if __name__ == "__main__":
    main()
