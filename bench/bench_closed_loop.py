#!/usr/bin/env python3
"""The paper's closed loop (its Fig. 1), measured round after round, for each robot.

Round k, in a new layout L_k (a rearrangement of room 73B2):
  1. fetch-can with the current model, from the original annotated world; the semantic map at the
     end is saved (the "before" success);
  2. one closed-loop round (closed_loop.run_round, what closed_loop_round runs): the saved map,
     its furniture first put where a first acquisition's depth shows it, labels frames acquired
     in L_k; the model is fine-tuned on the first training's frames plus every round's; the next
     model is written;
  3. ground-truth mean IU of the model before and after, in L_k and in L_{k+1} (not yet visited);
  4. fetch-can in L_k again with the next model (the "after" success);
  5. label quality (label_quality's mean IoU against the truth, every class) of the map-labelled frames, and of frames
     of the same poses labelled from the true layout instead (the same acquisition, seeded alike).

The first training's frames are re-acquired in process from the layouts the RGB model was trained on
(models/README.md), or given with --first-training (the RGB-D model's fifty layouts).  Prints a table per robot and writes OUTPUT/closed_loop_iu.png.

Run: ./with_env.sh python3 bench/bench_closed_loop.py --first-seed 3100 --rounds 5 -o /tmp/loop  (--resume: on after the recorded rounds)
"""
import argparse
import json
import os
import shutil
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

# The shipped model's layouts (models/README.md): the original room and seeds 101-109, the last two
# with the humanoid.
FIRST_TRAINING = [(None, "pr2")] + [(seed, "pr2" if seed <= 107 else "hrp2") for seed in range(101, 110)]


def first_training_frames(out, duration, width, height):
    """The first training's datasets, acquired in process (labelled from each layout itself)."""
    from semantic_map_navigation.closed_loop import RoundOptions, acquire_from_map
    from semantic_map_navigation.dataset.sim_acquisition import AcquisitionOptions
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.world import load_world
    base = ROOT / "worlds" / "room73b2.yaml"
    directories = []
    for seed, robot in FIRST_TRAINING:
        directory = os.path.join(out, f"train_{seed or 'original'}")
        directories.append(directory)
        if os.path.exists(os.path.join(directory, "dataset.yaml")):
            continue
        world_file = str(base)
        if seed is not None:
            world_file = os.path.join(out, f"room_{seed}.yaml")
            rearrange(load_world(base), seed).save(world_file)
        options = RoundOptions(width=width, height=height, acquisition=AcquisitionOptions(duration=duration, seed=7))
        report = acquire_from_map(world_file, world_file, robot, directory, options)
        print(f"  first training, {seed or 'original'} ({robot}): {report.line()}", flush=True)
    return directories


def label_quality(directory):
    """(label_quality's mean IoU of the labels against the truth, every class; share of badly labelled
    frames; each class's IoU, NaN where neither labels nor truth have it)."""
    from semantic_map_navigation.dataset.quality import grade_dataset
    graded = grade_dataset(directory)
    return float(np.nanmean(graded["iou"])), graded["bad_share"], [float(iou) for iou in graded["iou"]]


def fetch(model, layout_file, robot, seed):
    from semantic_map_navigation.robot_profile import load_profile
    from semantic_map_navigation.segmentation.inference import Segmenter
    from semantic_map_navigation.tasks.fetch_can import run_fetch_can
    from semantic_map_navigation.world import load_world
    annotated = load_world(ROOT / "worlds" / "room73b2.yaml")
    return run_fetch_can(annotated, load_world(layout_file), load_profile(robot), "semantic",
                         Segmenter.from_checkpoint(model), "model", seed=seed)


def mean_iu(model, layout_file, robot, frames, seed):
    from semantic_map_navigation.segmentation.inference import Segmenter
    from semantic_map_navigation.segmentation.metrics import label_accuracy_score
    from semantic_map_navigation.segmentation.sim_evaluation import grade
    segmenter = Segmenter.from_checkpoint(model)
    return label_accuracy_score(grade(segmenter, layout_file, robot, frames, 320, 240, seed))[2]


def run_robot(job):
    import torch
    from semantic_map_navigation.atomic_file import atomic_open
    from semantic_map_navigation.closed_loop import RoundError, RoundOptions, acquire_from_map, run_round
    from semantic_map_navigation.coverage import MovingAroundOptions, NoWaypoint
    from semantic_map_navigation.dataset.sim_acquisition import AcquisitionOptions
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.world import load_world
    robot, args, old = job
    torch.set_num_threads(args.threads)
    out = os.path.join(args.output, robot)
    os.makedirs(out, exist_ok=True)
    base = load_world(ROOT / "worlds" / "room73b2.yaml")
    layouts = []
    for seed in range(args.first_seed, args.first_seed + args.rounds + 1):  # one more: the not yet visited
        path = os.path.join(out, f"layout_{seed}.yaml")
        rearrange(base, seed).save(path)
        layouts.append((seed, path))
    model = str(args.model)
    datasets = list(old)
    rows, done = [], 0
    record = os.path.join(out, "rounds.json")
    if args.resume and os.path.exists(record):
        rows, model, datasets, done = resumed(out, record, model, datasets)
        print(f"  {robot}: resuming after round {done} (model {model})", flush=True)
    for k in range(done, args.rounds):
        seed, layout = layouts[k]
        _, next_layout = layouts[k + 1]
        started = time.perf_counter()
        round_dir = os.path.join(out, f"round_{k + 1}")
        if os.path.exists(round_dir):
            shutil.rmtree(round_dir)
        os.makedirs(round_dir)
        before = fetch(model, layout, robot, seed)
        saved_map = os.path.join(round_dir, "map.yaml")
        before.semantic_map.save(saved_map)
        options = RoundOptions(iterations=args.iterations, lr=args.lr, seed=k, calibrate=args.calibrate,
                               average_decay=args.average_decay, fine_tunes=args.fine_tunes,
                               min_label_recall=(RoundOptions.min_label_recall if args.min_label_recall is None
                                                 else args.min_label_recall),
                               doubt_probability=args.doubt_probability, min_map_agreement=args.min_map_agreement,
                               hold_out_every=(RoundOptions.hold_out_every if args.hold_out_every is None
                                               else args.hold_out_every),
                               hold_out_tolerance=args.hold_out_tolerance,
                               sighted_refinement=args.sighted_refinement,
                               acquisition=AcquisitionOptions(duration=args.duration, seed=k,
                                                              moving=MovingAroundOptions(grid_step=args.grid_step)))
        next_model = os.path.join(round_dir, "next.pt")
        try:
            report = run_round(saved_map, layout, robot, model, datasets, round_dir, next_model, options)
        except (RoundError, NoWaypoint) as error:  # the round is lost, the loop goes on with the same model
            print(f"  {robot} round {k + 1} (layout {seed}): no round: {error}", flush=True)
            continue
        world_labelled = os.path.join(round_dir, "frames_from_true_layout")
        acquire_from_map(layout, layout, robot, world_labelled, options)
        map_quality, world_quality = label_quality(report.frames_dir), label_quality(world_labelled)
        iu = {name: mean_iu(m, path, robot, args.frames, 7) for name, m, path in
              (("own_before", model, layout), ("own_after", next_model, layout),
               ("next_before", model, next_layout), ("next_after", next_model, next_layout))}
        members = member_figures(round_dir, report, layout, next_layout, robot, args.frames)
        after = fetch(next_model, layout, robot, seed)
        rows.append(dict(round=k + 1, seed=seed, ok_before=before.succeeded, ok_after=after.succeeded,
                         map_refinement=[line.line() for line in report.refinement],
                         kept=report.acquisition.kept, map_label_iou=map_quality[0], world_label_iou=world_quality[0],
                         map_bad=map_quality[1], world_bad=world_quality[1], map_label_class_iou=map_quality[2],
                         wall=time.perf_counter() - started,
                         ignored=report.vetting.ignored if report.vetting else [],
                         label_recall=report.vetting.recall if report.vetting else [],
                         map_agreement=report.vetting.agreement if report.vetting else None,
                         held_out=vars(report.check) if report.check else None, kept_model=report.kept_model,
                         **members, **iu))
        print(f"  {robot} round {k + 1} (layout {seed}): mean IU {iu['own_before']:.3f} -> {iu['own_after']:.3f}, "
              f"next layout {iu['next_before']:.3f} -> {iu['next_after']:.3f}; fetch-can "
              f"{'ok' if before.succeeded else 'failed'} -> {'ok' if after.succeeded else 'failed'}; "
              f"{report.acquisition.kept} frames; {rows[-1]['wall']:.0f} s", flush=True)
        for line in rows[-1]["map_refinement"]:
            print(f"    map: {line}", flush=True)
        print(f"    map labels' IoU against the truth, per class: {per_class_line(map_quality[2])}", flush=True)
        if report.vetting is not None:
            # beside the IoU above, what a threshold on the recall would have kept or ignored
            print(f"    label vetting: {report.vetting.line()}", flush=True)
        if report.check is not None:
            print(f"    held-out places: {report.check.line()}", flush=True)
        if members:
            print(f"    the averaged fine-tunes alone: its layout "
                  f"{', '.join(f'{iu:.3f}' for iu in members['members_own'])}, next layout "
                  f"{', '.join(f'{iu:.3f}' for iu in members['members_next'])} "
                  f"(the first is the fine-tune one seed would have made)", flush=True)
        datasets.append(report.frames_dir)
        model = next_model
        with atomic_open(record) as stream:  # rewritten each round: --resume reads it back
            json.dump(rows, stream, indent=1)
    return robot, rows


def member_figures(round_dir, report, layout, next_layout, robot, frames):
    """{members_own, members_next}: mean IU of each fine-tune that a round with fine_tunes above 1
    averaged, in its layout and the next; empty when there were none (one fine-tune, or the model kept)."""
    members = sorted(Path(round_dir, "training").glob("fine_tune_*/best.pt"),
                     key=lambda path: int(path.parent.name.rsplit("_", 1)[1]))
    if report.kept_model or not members:
        return {}
    return {"members_own": [mean_iu(str(path), layout, robot, frames, 7) for path in members],
            "members_next": [mean_iu(str(path), next_layout, robot, frames, 7) for path in members]}


def table_lines(results):
    """The rounds as one markdown table: models/README.md's closed-loop tables."""
    yield ("| robot | round | layout | mean IU before -> after (its layout) | next layout before -> after | "
           "fetch-can before -> after | frames | label IoU from map / from true layout | "
           "held-out places: mean IU (map labels) before -> after | ignored |")
    yield "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    for robot, rows in results:
        for r in rows:
            check = r.get("held_out")  # None when the check was off, absent in records older than it
            held = (f"{check['held_out']} of {check['places']} places: {check['mean_iu_before']:.3f} -> "
                    f"{check['mean_iu_after']:.3f}" if check else "-")
            yield (f"| {robot} | {r['round']} | {r['seed']} | {r['own_before']:.3f} -> {r['own_after']:.3f} "
                   f"({r['own_after'] - r['own_before']:+.3f}) | {r['next_before']:.3f} -> {r['next_after']:.3f} | "
                   f"{'ok' if r['ok_before'] else 'failed'} -> {'ok' if r['ok_after'] else 'failed'} | {r['kept']}"
                   f"{' (model kept)' if r.get('kept_model') else ''} | "
                   f"{r['map_label_iou']:.3f} / {r['world_label_iou']:.3f} | {held} | "
                   f"{', '.join(r.get('ignored', [])) or 'none'} |")


def per_class_line(values):
    return ", ".join("-" if np.isnan(value) else f"{value:.2f}" for value in values)


def resumed(out, record, model, datasets):
    """(rows, model, datasets, rounds done) as the recorded rounds left them: the last recorded
    round's next model, and every recorded round's frames added to the training."""
    with open(record) as stream:
        rows = json.load(stream)
    for row in rows:
        round_dir = os.path.join(out, f"round_{row['round']}")
        for needed in ("next.pt", os.path.join("frames", "dataset.yaml")):
            if not os.path.exists(os.path.join(round_dir, needed)):
                sys.exit(f"--resume: {record} records round {row['round']}, but {round_dir} lacks {needed}")
        datasets = datasets + [os.path.join(round_dir, "frames")]
        model = os.path.join(round_dir, "next.pt")
    return rows, model, datasets, max((row["round"] for row in rows), default=0)


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from semantic_map_navigation.atomic_file import replace_atomically
    figure, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 3.8), squeeze=False)
    for axis, (robot, rows) in zip(axes[0], results):
        rounds = [r["round"] for r in rows]
        axis.plot(rounds, [r["own_before"] for r in rows], "o--", label="its layout, before the round")
        axis.plot(rounds, [r["own_after"] for r in rows], "o-", label="its layout, after the round")
        axis.plot(rounds, [r["next_before"] for r in rows], "s:", label="next layout (not yet visited), before")
        axis.set_title(f"{robot}: ground-truth mean IU per round")
        axis.set_xlabel("round (a new layout each)")
        axis.set_ylim(0, 1)
        axis.set_xticks(rounds)
        axis.legend(fontsize=7)
    figure.tight_layout()
    replace_atomically(path, lambda temporary: figure.savefig(temporary, dpi=90), suffix=".png")


def main():
    from semantic_map_navigation.arguments import average_decay, boolean, cli, non_negative_float, positive_float, positive_int, unit_interval
    from semantic_map_navigation.closed_loop import RoundOptions
    from semantic_map_navigation.coverage import MovingAroundOptions
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--first-seed", type=int, default=3100)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--robots", nargs="+", default=["pr2", "hrp2"])
    parser.add_argument("--model", default=str(ROOT / "models" / "compact_room73b2.pt"))
    parser.add_argument("--duration", type=float, default=300.0, help="sim seconds of acquisition per round")
    parser.add_argument("--grid-step", type=cli(positive_float), default=MovingAroundOptions.grid_step,
                        help="metres between the round's moving-around waypoints")
    parser.add_argument("--iterations", type=cli(positive_int), default=RoundOptions.iterations,
                        help="fine-tuning iterations per round")
    parser.add_argument("--lr", type=cli(positive_float), default=RoundOptions.lr)
    parser.add_argument("--frames", type=int, default=60, help="frames per mean IU")
    parser.add_argument("--calibrate", action="store_true", help="fit each next model's class offsets on its round's frames")
    parser.add_argument("--min-label-recall", type=float,
                        help="ignore a class's labels for a round when the current model calls fewer than this share of "
                             "them by it (0: off; default: RoundOptions's, what closed_loop_round uses)")
    parser.add_argument("--doubt-probability", type=cli(non_negative_float), default=RoundOptions.doubt_probability,
                        help="ignore a doubted class also where the model gives it at least this probability "
                             "(above 1: only where it calls it)")
    parser.add_argument("--min-map-agreement", type=cli(unit_interval), default=RoundOptions.min_map_agreement,
                        help="keep the model when it agrees with the map's labels left after vetting by a mean IU under "
                             "this (0: off)")
    parser.add_argument("--hold-out-every", type=int,
                        help="judge each round's fine-tune without every N-th place's frames on them first and keep the "
                             "model unless it gains there (0: off; default: RoundOptions's, what closed_loop_round uses)")
    parser.add_argument("--hold-out-tolerance", type=cli(unit_interval), default=RoundOptions.hold_out_tolerance,
                        help="keep a fine-tune that loses up to this mean IU on the held-out places (0: it must gain)")
    parser.add_argument("--sighted-refinement", type=cli(boolean), default=RoundOptions.sighted_refinement,
                        metavar="{true,false}",
                        help="look for furniture not found around the saved map's estimate where the current model sees "
                             "its class (default %(default)s)")
    parser.add_argument("--average-decay", type=cli(average_decay), default=RoundOptions.average_decay,
                        help="fine-tune keeping the moving average of the weights at this decay per iteration (0: off)")
    parser.add_argument("--fine-tunes", type=cli(positive_int), default=RoundOptions.fine_tunes,
                        help="fine-tunes per round, with successive seeds, whose weights are averaged into the next model")
    parser.add_argument("--threads", type=int, default=1, help="torch threads per robot")
    parser.add_argument("--resume", action="store_true",
                        help="go on after the rounds OUTPUT/ROBOT/rounds.json records, from their last model")
    parser.add_argument("--first-training", nargs="+", metavar="DIR",
                        help="the datasets --model was trained on (default: the RGB model's ten layouts, re-acquired)")
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)
    started = time.perf_counter()
    for directory in args.first_training or []:
        if not os.path.exists(os.path.join(directory, "dataset.yaml")):
            parser.error(f"--first-training: {directory} holds no dataset (no dataset.yaml)")
    old = args.first_training or first_training_frames(os.path.join(args.output, "first_training"), 300.0, 320, 240)
    with Pool(len(args.robots)) as pool:
        results = pool.map(run_robot, [(robot, args, old) for robot in args.robots], chunksize=1)
    print(f"\n{args.rounds} rounds per robot in {time.perf_counter() - started:.0f} s wall; layouts "
          f"{args.first_seed}-{args.first_seed + args.rounds - 1} (+{args.first_seed + args.rounds} not yet visited); "
          f"{args.iterations} fine-tuning iterations, {args.duration:.0f} s acquisition per round on a {args.grid_step:g} m lattice\n")
    for line in table_lines(results):
        print(line)
    for robot, rows in results:
        gain = np.mean([r["own_after"] - r["own_before"] for r in rows])
        next_gain = np.mean([r["next_after"] - r["next_before"] for r in rows])
        print(f"{robot}: mean gain in its layout {gain:+.3f}, in the next {next_gain:+.3f}; "
              f"fetch-can {sum(r['ok_before'] for r in rows)}/{len(rows)} before, {sum(r['ok_after'] for r in rows)}/{len(rows)} after; label IoU map {np.mean([r['map_label_iou'] for r in rows]):.3f}"
              f" vs true layout {np.mean([r['world_label_iou'] for r in rows]):.3f}")
        averaged = [r for r in rows if "members_own" in r]
        if averaged:
            for layout in ("own", "next"):
                first = np.mean([r[f"members_{layout}"][0] - r[f"{layout}_before"] for r in averaged])
                each = np.mean([np.mean(r[f"members_{layout}"]) - r[f"{layout}_before"] for r in averaged])
                soup = np.mean([r[f"{layout}_after"] - r[f"{layout}_before"] for r in averaged])
                print(f"{robot}, the {len(averaged)} rounds that averaged fine-tunes, mean gain in "
                      f"{'its' if layout == 'own' else 'the next'} layout: {soup:+.3f} averaged, {first:+.3f} the first "
                      f"fine-tune alone, {each:+.3f} each alone on average")
    png = os.path.join(args.output, "closed_loop_iu.png")
    plot(results, png)
    print(f"plot: {png}")


if __name__ == "__main__":
    main()
