#!/usr/bin/env python3
"""What moves a closed-loop round's figure: each round that bench_closed_loop.py recorded is
fine-tuned again from the model it started from, on the same old frames, with the settings it ran
with, and one thing changed:
  --labels true-layout  its own frames labelled from the true layout instead of the saved map
                        (frames_from_true_layout: the same poses, the acquisition seeded alike);
                        label vetting is off, since labels from the truth need no doubting;
  --labels map          its own frames as run (map labels, vetting at RoundOptions's threshold,
                        bench_closed_loop's default); with --seed-offset,
                        another training seed: how much the seed alone moves the round's figure;
                        with --doubt-probability, another share of a doubted class ignored
                        (above 1: only where the model calls it, as vetting did before 0.05),
                        and with --ignored-only only the rounds whose vetting ignored a class;
                        with --iterations, --lr or --new-share, the fine-tune itself changed
                        (the loop's recipe, which its rounds always ran with).
The held-out check is off for the refit (a refit is the fine-tune of a round that goes on); a round
whose check kept the model is refitted all the same, and marked.  The loop goes on as it ran: round
k+1 is refitted from round k's recorded next model, on the recorded rounds' map-labelled frames.

Prints, per round, ground-truth mean IU before the round, after it as run and after the refit, in
the round's layout and in the next one, graded as bench_closed_loop.py grades (same frames, seed).

Run: ./with_env.sh python3 bench/bench_round_refit.py -o OUT --model M0 --first-training D/train_*
     [--labels true-layout|map] [--seed-offset N] [--doubt-probability P [--ignored-only]] [--rounds K]
     [--iterations N] [--lr LR] [--new-share S]  (the fine-tune's own settings, each tried alone)
(OUT, M0 and the datasets as the bench_closed_loop.py run that recorded OUT was given them)
"""
import argparse
import json
import os
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "bench"))

from bench_closed_loop import mean_iu  # noqa: E402  (the loop's own grading, so the figures compare)


def recorded_rounds(out, robot):
    """The rounds OUT/ROBOT/rounds.json records; exits naming the file or directory that is missing."""
    record = os.path.join(out, robot, "rounds.json")
    if not os.path.exists(record):
        sys.exit(f"{record}: no such file (run bench/bench_closed_loop.py -o {out} --robots {robot} first)")
    with open(record) as stream:
        rows = json.load(stream)
    for row in rows:
        round_dir = os.path.join(out, robot, f"round_{row['round']}")
        for needed in ("next.pt", "frames", "frames_from_true_layout"):
            if not os.path.exists(os.path.join(round_dir, needed)):
                sys.exit(f"{record} records round {row['round']}, but {round_dir} lacks {needed}")
    return rows


def refit_robot(job):
    import torch
    from semantic_map_navigation.closed_loop import RoundOptions
    robot, args = job
    torch.set_num_threads(args.threads)
    out = os.path.join(args.output, robot)
    variant = f"refit_{args.labels}_seed{args.seed_offset:+d}"
    if args.average_decay:
        variant += f"_average{args.average_decay:g}"
    if args.doubt_probability != RoundOptions.doubt_probability:
        variant += f"_doubt{args.doubt_probability:g}"
    # each setting that differs from the loop's names the variant, so two refits never share a directory
    for name in ("iterations", "lr", "new_share"):
        if getattr(args, name) != getattr(RoundOptions, name):
            variant += f"_{name}{getattr(args, name):g}"
    work = os.path.join(out, variant)
    os.makedirs(work, exist_ok=True)
    model, datasets, rows = str(args.model), list(args.first_training), []
    for row in recorded_rounds(args.output, robot)[:args.rounds]:
        round_dir = os.path.join(out, f"round_{row['round']}")
        if row.get("ignored") or not args.ignored_only:
            rows.append(refit_round(row, model, datasets, round_dir, work, robot, args))
        # the loop goes on as it ran: from the round's own next model, with its map-labelled frames
        datasets = datasets + [os.path.join(round_dir, "frames")]
        model = os.path.join(round_dir, "next.pt")
    return robot, rows


def refit_round(row, model, datasets, round_dir, work, robot, args):
    """The recorded round `row` fine-tuned again from `model` on `datasets` plus its own frames:
    the row with own_refit, next_refit and refit_wall added."""
    from semantic_map_navigation.closed_loop import RoundOptions, fine_tune
    k = row["round"]
    started = time.perf_counter()
    truth = args.labels == "true-layout"
    # bench_closed_loop's settings for round k (its seed is k - 1), less the checks that would keep the model
    options = RoundOptions(iterations=args.iterations, lr=args.lr, new_share=args.new_share,
                           seed=k - 1 + args.seed_offset, hold_out_every=0, min_map_agreement=0,
                           average_decay=args.average_decay, doubt_probability=args.doubt_probability,
                           min_label_recall=0 if truth else RoundOptions.min_label_recall)
    refit = os.path.join(work, f"next_{k}.pt")
    fine_tune(model, datasets + [os.path.join(round_dir, "frames_from_true_layout" if truth else "frames")],
              os.path.join(work, f"training_{k}"), refit, options)
    out = os.path.dirname(round_dir)
    own = mean_iu(refit, os.path.join(out, f"layout_{row['seed']}.yaml"), robot, args.frames, 7)
    following = mean_iu(refit, os.path.join(out, f"layout_{row['seed'] + 1}.yaml"), robot, args.frames, 7)
    refitted = dict(row, own_refit=own, next_refit=following, refit_wall=time.perf_counter() - started)
    print(f"  {robot} round {k} (layout {row['seed']}): its layout {row['own_before']:.3f} -> as run "
          f"{row['own_after']:.3f}, refit {own:.3f}; next layout {row['next_before']:.3f} -> "
          f"{row['next_after']:.3f}, {following:.3f}; {refitted['refit_wall']:.0f} s", flush=True)
    return refitted


def table_lines(results):
    yield ("| robot | round | layout | its layout: before -> as run / refit | "
           "next layout: before -> as run / refit | label IoU from map / from true layout | ignored as run |")
    yield "| --- | --- | --- | --- | --- | --- | --- |"
    for robot, rows in results:
        for r in rows:
            yield (f"| {robot} | {r['round']} | {r['seed']} | {r['own_before']:.3f} -> {r['own_after']:.3f}"
                   f"{' (model kept)' if r.get('kept_model') else ''} / {r['own_refit']:.3f} | "
                   f"{r['next_before']:.3f} -> {r['next_after']:.3f} / {r['next_refit']:.3f} | "
                   f"{r['map_label_iou']:.3f} / {r['world_label_iou']:.3f} | {', '.join(r.get('ignored', [])) or 'none'} |")


def mean_gain(rows, after, before):
    return float(np.mean([r[after] - r[before] for r in rows]))


def mean_difference(rows, layout):
    """Mean absolute difference between the refit's figure and the figure as run, in `layout` ("own", "next")."""
    return float(np.mean([abs(r[f"{layout}_refit"] - r[f"{layout}_after"]) for r in rows]))


def main():
    from semantic_map_navigation.arguments import average_decay, cli, non_negative_float, positive_float, positive_int, unit_interval
    from semantic_map_navigation.closed_loop import RoundOptions
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", required=True, help="a bench_closed_loop.py output directory")
    parser.add_argument("--robots", nargs="+", default=["pr2", "hrp2"])
    parser.add_argument("--model", required=True, help="the model the recorded run's first round started from")
    parser.add_argument("--first-training", nargs="+", required=True, metavar="DIR",
                        help="the datasets the recorded run was given as --first-training")
    parser.add_argument("--iterations", type=cli(positive_int), default=RoundOptions.iterations,
                        help="fine-tuning iterations (default: the loop's, as the recorded run)")
    parser.add_argument("--lr", type=cli(positive_float), default=RoundOptions.lr,
                        help="fine-tuning learning rate (default: the loop's, as the recorded run)")
    parser.add_argument("--new-share", type=cli(unit_interval), default=RoundOptions.new_share,
                        help="share of each batch drawn from the round's own frames (default: the loop's)")
    parser.add_argument("--frames", type=int, default=60, help="frames per mean IU, as the recorded run")
    parser.add_argument("--labels", choices=["true-layout", "map"], default="true-layout",
                        help="the round's own frames labelled from the true layout, or from the map as run")
    parser.add_argument("--seed-offset", type=int, default=0, help="added to each round's training seed")
    parser.add_argument("--rounds", type=int, help="refit only the first ROUNDS recorded rounds (default: all)")
    parser.add_argument("--doubt-probability", type=cli(non_negative_float), default=RoundOptions.doubt_probability,
                        help="with --labels map: ignore a doubted class also where the model gives it at least this "
                             "probability (above 1: only where it calls it)")
    parser.add_argument("--ignored-only", action="store_true",
                        help="refit only the rounds whose vetting ignored a class (those --doubt-probability changes)")
    parser.add_argument("--average-decay", type=cli(average_decay), default=RoundOptions.average_decay,
                        help="fine-tune keeping the moving average of the weights at this decay per iteration (0: off)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads per robot")
    args = parser.parse_args()
    if not os.path.exists(args.model):
        parser.error(f"--model: {args.model}: no such file")
    for directory in args.first_training:
        if not os.path.exists(os.path.join(directory, "dataset.yaml")):
            parser.error(f"--first-training: {directory} holds no dataset (no dataset.yaml)")
    # every file is checked before any fine-tune starts
    if args.rounds is not None and args.rounds < 1:
        parser.error(f"--rounds: {args.rounds}: at least 1")
    if args.ignored_only and args.labels != "map":
        parser.error("--ignored-only: with --labels map (labels from the true layout are not vetted)")
    refitted = [row for robot in args.robots for row in recorded_rounds(args.output, robot)[:args.rounds]
                if row.get("ignored") or not args.ignored_only]
    if not refitted:
        sys.exit(f"{args.output}: no recorded round to refit{' whose vetting ignored a class' if args.ignored_only else ''}")
    started = time.perf_counter()
    with Pool(len(args.robots)) as pool:
        results = pool.map(refit_robot, [(robot, args) for robot in args.robots], chunksize=1)
    print(f"\n{sum(len(rows) for _, rows in results)} rounds refitted in {time.perf_counter() - started:.0f} s wall\n")
    for line in table_lines(results):
        print(line)
    for robot, rows in results:
        if not rows:
            continue
        print(f"{robot}: mean gain in its layout {mean_gain(rows, 'own_after', 'own_before'):+.3f} as run, "
              f"{mean_gain(rows, 'own_refit', 'own_before'):+.3f} refitted; in the next "
              f"{mean_gain(rows, 'next_after', 'next_before'):+.3f} and {mean_gain(rows, 'next_refit', 'next_before'):+.3f}; "
              f"refit minus as run, mean absolute: {mean_difference(rows, 'own'):.3f} in its layout, "
              f"{mean_difference(rows, 'next'):.3f} in the next")


if __name__ == "__main__":
    main()
