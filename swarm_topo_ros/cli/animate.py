"""``swarm-topo animate RUN --out run.gif|run.mp4``: the swarm beside the live Betti numbers, one frame per barcode."""
from __future__ import annotations

import argparse
from pathlib import Path

from swarm_topo_ros.cli import validate as v


def existing_path(text: str) -> Path:
    """A ``type=`` for a path that must exist (a run directory, a bag directory or its .mcap)."""
    p = Path(text)
    if not p.exists():
        raise argparse.ArgumentTypeError(f"no such run directory or bag: {text}")
    return p


def dpi_value(text: str) -> float:
    """Pixels per inch, 10..600."""
    value = v.positive_finite_float(text)
    if not 10 <= value <= 600:
        raise argparse.ArgumentTypeError(f"must be a number of pixels per inch in 10..600, got {text}")
    return value


def _check_out(args: argparse.Namespace) -> None:
    from swarm_topo_ros.viz.animation import AnimationError, check_writer

    if args.out.is_dir():
        raise v.OptionConflict(f"argument --out: {args.out} is a directory; give a file ending in .gif or .mp4")
    try:
        check_writer(args.out)
    except AnimationError as exc:
        raise v.OptionConflict(f"argument --out: {exc}") from None


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "animate", help="animate a run: the swarm in its arena beside the Betti numbers and the current barcode",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        description="Draw one frame per barcode of a run (the sim times of its /barcodes messages: one per "
                    "barcode period, plus the phase ends): left the arena (walls and holes, mm) and every agent "
                    "at that time; right the Betti numbers b0, b1 of every barcode so far over sim time "
                    "(hollow markers: verdict undetermined; phases shaded) and the H0 / H1 bars of the frame's "
                    "barcode. RUN is the directory of 'swarm-topo run --out' with the run's bag (--record), a bag "
                    "directory, or its .mcap file. Positions come from the bag's /ground_truth/poses (a run with "
                    "--ground-truth) or, without them (or with --simulate), are re-simulated from summary.json "
                    "(arena, agents, seed, phases) and checked against the bag's encounter tags; the title says "
                    "which. .gif is written with Pillow, .mp4 with ffmpeg (must be installed). Exit 2 on a bad "
                    "option or input.")
    p.add_argument("run", type=existing_path, metavar="RUN",
                   help="run directory (summary.json + bag), bag directory or .mcap file")
    p.add_argument("--out", required=True, type=Path, metavar="FILE",
                   help="animation to write: FILE.gif (Pillow) or FILE.mp4 (ffmpeg); parents are created")
    p.add_argument("--fps", type=v.positive_finite_float, default=4.0, help="frames per second of the file")
    p.add_argument("--dpi", type=dpi_value, default=80.0,
                   help="pixels per inch (the figure is 11 x 5.6 in: 880 x 448 pixels at 80)")
    p.add_argument("--simulate", action="store_true",
                   help="re-simulate the positions from summary.json even when the bag has ground-truth poses")
    p.add_argument("--arena", default=None, metavar="{d1,d2,d3,FILE}",
                   help="draw (and re-simulate in) this arena instead of the run's (the bag's /ground_truth/arena, "
                        "else summary.json's arena)")
    p.set_defaults(func=run)
    v.add_check(p, _check_out)


def run(args: argparse.Namespace) -> int:
    from swarm_topo_ros.cli.common import bad_input
    from swarm_topo_ros.viz.animation import AnimationError, write_animation
    from swarm_topo_ros.viz.run_data import RunDataError, load_run

    try:
        frames, report = load_run(args.run, simulate=args.simulate, arena=args.arena)
    except RunDataError as exc:
        bad_input(str(exc))
    if report["positions"] == "re-simulated":
        print(f"positions re-simulated: {report['check']}")
    try:
        n = write_animation(frames, args.out, fps=args.fps, dpi=args.dpi)
    except AnimationError as exc:
        bad_input(str(exc))
    t0, t1 = frames.barcodes[0].t, frames.barcodes[-1].t
    print(f"{report['bag']}: {n} frames (barcodes at {t0:g} .. {t1:g} s), positions {report['positions']} -> "
          f"{args.out} ({args.out.stat().st_size / 1024:.0f} KiB)")
    return 0
