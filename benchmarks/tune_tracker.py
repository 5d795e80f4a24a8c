"""The tracker's ID switches and CLEAR-MOT before and after its rework, on HERMES test robots.

    python benchmarks/tune_tracker.py [--runs bot-360-075-075 bo-360-090-090] [--robots 20] [--docs]
    python benchmarks/tune_tracker.py --anatomy [--runs ...] [--robots 10] [--docs]

Per run (datasets/hermes/corridor_bidirectional/<run>.txt) the first ``--robots`` test robots
(the perception stage's choice; all if omitted) are perceived as the stage does (legs, 2 cm
range noise, 1 % dropped returns, seed 0), and their detections tracked three ways:

- ``before``: the detector of revision ``BEFORE`` (``max_leg_pair_m=0.55``, no pair repair) and
  its tracker (``git show``);
- ``detector``: this detector, the tracker of ``BEFORE``;
- ``after``: this detector and this tracker (the defaults).

Scored with ``count_mot`` (the same counts as motmetrics) over the reported tracks, occluded
persons as don't-care (``dontcare``) and visible only (``visible``); switches per person are
the dontcare ID switches over the distinct persons each robot saw, summed over robots. Prints
a markdown table; ``--docs`` writes it into docs/perception.md's marked section.

``--anatomy``: where this tracker's ID switches come from (:func:`anatomy`), section
``switch_anatomy``. ``--ceilings``: the same tracker on better inputs than the detector's
(:func:`ceiling_inputs`), section ``switch_ceilings``. ``--associations``: this tracker with
each association at two confirmations (``ASSOCIATIONS``; ``learned`` reads
models/affinity/hermes.npz), section ``associations``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench_perception import LEARNED, tracker_at  # noqa: E402

from crowdkit.io import read_trajectories  # noqa: E402
from crowdkit.perception import DetectorParams, PerceptionParams, TrackerParams  # noqa: E402
from crowdkit.perception.chain import (  # noqa: E402
    RobotPerception,
    mot_sequences,
    perceive_robot,
    perception_schedule,
)
from crowdkit.perception.detect import SINGLE  # noqa: E402
from crowdkit.perception.evaluation import clear_mot  # noqa: E402
from crowdkit.perception.mot import count_mot  # noqa: E402
from crowdkit.perception.track import track_sequence  # noqa: E402
from crowdkit.sensing.robot import LidarSensor  # noqa: E402
from pipelines.docsection import write_command_section  # noqa: E402

BEFORE = "85f52f4"
OLD_DETECTOR = DetectorParams(max_leg_pair_m=0.55, repair_pairs=False)


def perceive(run: str, n_robots: int | None, detector: DetectorParams):
    traj = read_trajectories(ROOT / f"datasets/hermes/corridor_bidirectional/{run}.txt",
                             format="hermes_txt")
    params = PerceptionParams(range_noise_m=0.02, dropout=0.01, detector=detector)
    return [perceive_robot(traj, robot_id=rid, frames=frames, sensor=LidarSensor().sense_kwargs(),
                           params=params)
            for rid, frames in perception_schedule(traj, robots="test")[:n_robots]]


def score(runs, track, params) -> dict[str, dict]:
    counts = {"dontcare": [], "visible": []}
    for r in runs:
        det = r.detections
        frames = r.frames["frame"].to_numpy()
        groups = dict(tuple(det.groupby("frame")))
        z = [groups[f][["x", "y"]].to_numpy(float) if f in groups else [] for f in frames]
        extra = {}
        if track is track_sequence and "kind" in det:   # the tracker of this revision
            extra["single"] = [groups[f]["kind"].to_numpy() == SINGLE if f in groups else []
                               for f in frames]
        if "update_x" in det:     # ceiling_inputs' "update only" variant
            extra["update_xy"] = [groups[f][["update_x", "update_y"]].to_numpy(float)
                                  if f in groups else [] for f in frames]
        if "label" in det:        # ceiling_inputs' "association told by the truth"
            extra["labels"] = [groups[f]["label"].to_numpy() if f in groups else []
                               for f in frames]
        tr = track(frames, r.frames["t"].to_numpy(), z, params, **extra)
        p = RobotPerception(r.robot_id, r.frames, det, tr, r.truth)
        for c in counts:
            counts[c].append(count_mot(*mot_sequences(p, counting=c, match_m=0.5), match_m=0.5))
    return {c: clear_mot(v) for c, v in counts.items()}


CEILINGS = {
    "detections": "the detector's output (the default)",
    "association told by the truth": "the detector's output, and a track is associated only "
                                     "with false positives or detections of the person whose "
                                     "detection last updated it",
    "true single-leg centres, update only": "each single-leg detection that matched a person is "
                                            "associated where it is, and the track it is "
                                            "assigned to is updated with that person's true "
                                            "centre",
    "true single-leg centres": "each single-leg detection that matched a person moved to that "
                               "person's true centre",
    "true centres": "each detection that matched a person moved to that person's true centre",
    "visible persons": "the true centre of every visible person, nothing else (a perfect detector)",
}


# each association at the old confirmation (3 hits) and the default (4; learned: the main job's)
ASSOCIATIONS = {"joint, 3 hits": dataclasses.replace(TrackerParams(), birth_hits=3),
                "joint": TrackerParams(),
                "learned, 3 hits": dataclasses.replace(LEARNED, birth_hits=3),
                "learned (main job)": LEARNED}


def ceiling_inputs(runs, variant: str):
    """The runs with their detections replaced as ``CEILINGS[variant]`` says (truth: the
    perception chain's per-frame persons, their ``visible`` flag and true centres)."""
    import numpy as np
    import pandas as pd

    out = []
    for r in runs:
        det = r.detections
        if variant.startswith("true"):
            centre = r.truth.set_index(["frame", "agent_id"])[["x", "y"]]
            hit = det["matched"].to_numpy(bool)
            if variant.startswith("true single-leg centres"):
                hit = hit & (det["kind"].to_numpy() == SINGLE)
            keys = pd.MultiIndex.from_arrays([det["frame"][hit], det["gt_agent"][hit]])
            det = det.copy()
            moved = ["x", "y"]
            if variant.endswith("update only"):
                det["update_x"], det["update_y"] = det["x"], det["y"]
                moved = ["update_x", "update_y"]
            det.loc[hit, moved] = centre.loc[keys].to_numpy()
        elif variant == "association told by the truth":
            det = det.assign(label=np.where(det["matched"], det["gt_agent"], -1))
        elif variant == "visible persons":
            det = r.truth[r.truth["visible"]][["frame", "x", "y"]]
        out.append(RobotPerception(r.robot_id, r.frames, det, r.tracks, r.truth))
    return out


def anatomy(runs, young_s: float = 1.25) -> dict[str, float]:
    """Counts of where the dontcare ID switches of the runs' tracks (the default tracker) come
    from.

    - switches: motmetrics' SWITCH events (dontcare); ``after a miss``: the person had not been
      matched in the frame before; ``young``: the new track was younger than ``young_s``;
    - hand-overs: consecutive updates of one confirmed track by detections of two different
      persons (a detection's person: the one it matched, ``gt_agent``); ``own undetected``:
      the track's previous person had no detection in that frame; ``newcomer``: no other track
      was updated by the new person's detection in the frame before; the jump: the detection's
      distance from the track's position at its previous update, hand-overs against updates by
      the same person (medians, m).
    """
    import numpy as np

    from crowdkit.perception.evaluation import mot_accumulator

    n = {k: 0 for k in ("switches", "after_miss", "young", "handovers", "own_undetected",
                        "newcomer")}
    jumps = {"handover": [], "same": []}
    for r in runs:
        det, frames, tr = r.detections, r.frames["frame"].to_numpy(), r.tracks
        groups = dict(tuple(det.groupby("frame")))
        # each update's person and detection position
        gt = {f: np.where(g["matched"], g["gt_agent"], -1) for f, g in groups.items()}
        upd = tr[tr["detection"] >= 0].sort_values(["track_id", "frame"], kind="stable")
        person = np.array([gt[f][k] for f, k in zip(upd["frame"], upd["detection"])])
        zxy = np.array([groups[f][["x", "y"]].to_numpy(float)[k]
                        for f, k in zip(upd["frame"], upd["detection"])]).reshape(-1, 2)
        tid, frame_of = upd["track_id"].to_numpy(), upd["frame"].to_numpy()
        prev_xy = upd[["x", "y"]].to_numpy(float)
        index = {f: i for i, f in enumerate(frames)}
        holders: dict[tuple, set] = {}   # (frame, person) -> the tracks its detection updated
        for f, t, who in zip(frame_of, tid, person):
            holders.setdefault((f, who), set()).add(t)
        for i in range(1, len(upd)):
            if tid[i] != tid[i - 1] or person[i] < 0 or person[i - 1] < 0:
                continue
            jump = float(np.hypot(*(zxy[i] - prev_xy[i - 1])))
            if person[i] == person[i - 1]:
                jumps["same"].append(jump)
                continue
            f = frame_of[i]
            n["handovers"] += 1
            jumps["handover"].append(jump)
            n["own_undetected"] += person[i - 1] not in set(gt[f])
            before = frames[index[f] - 1] if index[f] else None
            n["newcomer"] += not holders.get((before, person[i]), set()) - {tid[i]}
        p = RobotPerception(r.robot_id, r.frames, det, tr, r.truth)
        ev = mot_accumulator(*mot_sequences(p, counting="dontcare", match_m=0.5),
                             match_m=0.5).mot_events.reset_index()
        born = tr.groupby("track_id")["t"].min()
        t_of = r.frames["t"].to_numpy()
        last: dict[int, int] = {}
        for e in ev[ev["Type"].isin(["MATCH", "SWITCH"])].itertuples():
            if e.Type == "SWITCH":
                n["switches"] += 1
                n["after_miss"] += last.get(e.OId, -2) != e.FrameId - 1
                n["young"] += t_of[e.FrameId] - born[int(e.HId)] < young_s
            last[e.OId] = e.FrameId
    return {**n, "jump_handover_m": float(np.median(jumps["handover"])),
            "jump_same_m": float(np.median(jumps["same"]))}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", nargs="+", default=["bot-360-075-075", "bo-360-090-090"])
    ap.add_argument("--robots", type=int, default=None)
    ap.add_argument("--docs", action="store_true", help="write the table into docs/perception.md")
    ap.add_argument("--anatomy", action="store_true", help="where the ID switches come from")
    ap.add_argument("--ceilings", action="store_true",
                    help="the tracker on better inputs than the detector's")
    ap.add_argument("--associations", action="store_true",
                    help="the tracker with each association")
    args = ap.parse_args()
    if args.anatomy:
        return main_anatomy(args)
    if args.ceilings:
        return main_ceilings(args)
    if args.associations:
        return main_associations(args)
    old = tracker_at(BEFORE)
    if old is None:
        sys.exit(f"needs a git checkout with revision {BEFORE}")
    lines = ["| run | robots | frames | persons | variant | MOTA dontcare | IDF1 dontcare | "
             "switches / person | MOTA visible | IDF1 visible |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines))
    for run in args.runs:
        before_runs = perceive(run, args.robots, OLD_DETECTOR)
        after_runs = perceive(run, args.robots, DetectorParams())
        for name, runs, track, params in (
                ("before", before_runs, old.track_sequence, old.TrackerParams()),
                ("detector", after_runs, old.track_sequence, old.TrackerParams()),
                ("after", after_runs, track_sequence, TrackerParams())):
            m = score(runs, track, params)
            lines.append(table_row([run, len(runs), sum(len(r.frames) for r in runs),
                                    f"{m['dontcare']['unique_objects']:.0f}", name], m))
            print(lines[-1], flush=True)
    if args.docs:
        write_docs("tune_tracker", lines, f"before: detector and tracker of revision {BEFORE}; "
                   "detector: this detector, that tracker; after: both of this revision")


def table_row(cells: list, m: dict[str, dict]) -> str:
    """A markdown row: ``cells``, then MOTA / IDF1 dontcare, switches per person, MOTA / IDF1
    visible of :func:`score`'s counts ``m``."""
    dc, vis = m["dontcare"], m["visible"]
    counts = [f"{dc['mota']:.3f}", f"{dc['idf1']:.3f}",
              f"{dc['id_switches'] / dc['unique_objects']:.3f}", f"{vis['mota']:.3f}",
              f"{vis['idf1']:.3f}"]
    return "| " + " | ".join(str(c) for c in [*cells, *counts]) + " |"


def write_docs(section: str, lines: list[str], about: str = "") -> None:
    """The table ``lines`` into docs/perception.md's ``section``, under this command."""
    write_command_section(ROOT / "docs" / "perception.md", section, "\n".join(lines),
                          about=about)


def main_anatomy(args) -> None:
    cols = ("robots", "switches", "after a miss", "by a track < 1.25 s old", "hand-overs",
            "own person undetected", "to a person with no track", "jump, hand-over (m)",
            "jump, same person (m)")
    lines = [f"| run | {' | '.join(cols)} |", "|---|" + "---|" * len(cols)]
    print("\n".join(lines))
    for run in args.runs:
        runs = perceive(run, args.robots, DetectorParams())
        a = anatomy(runs)
        lines.append(f"| {run} | {len(runs)} | {a['switches']} | {a['after_miss']} | "
                     f"{a['young']} | {a['handovers']} | {a['own_undetected']} | "
                     f"{a['newcomer']} | {a['jump_handover_m']:.2f} | {a['jump_same_m']:.2f} |")
        print(lines[-1], flush=True)
    if args.docs:
        write_docs("switch_anatomy", lines)


def main_ceilings(args) -> None:
    lines = ["| run | robots | persons | input | MOTA dontcare | IDF1 dontcare | "
             "switches / person |", "|---|---|---|---|---|---|---|"]
    print("\n".join(lines))
    for run in args.runs:
        runs = perceive(run, args.robots, DetectorParams())
        for variant in CEILINGS:
            dc = score(ceiling_inputs(runs, variant), track_sequence, TrackerParams())["dontcare"]
            lines.append(f"| {run} | {len(runs)} | {dc['unique_objects']:.0f} | {variant} | "
                         f"{dc['mota']:.3f} | {dc['idf1']:.3f} | "
                         f"{dc['id_switches'] / dc['unique_objects']:.3f} |")
            print(lines[-1], flush=True)
    if args.docs:
        about = "; ".join(f"{k}: {v}" for k, v in CEILINGS.items())
        write_docs("switch_ceilings", lines, f"inputs: {about}")


def main_associations(args) -> None:
    lines = ["| run | robots | persons | tracker | MOTA dontcare | IDF1 dontcare | "
             "switches / person | MOTA visible | IDF1 visible |",
             "|---|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines))
    for run in args.runs:
        runs = perceive(run, args.robots, DetectorParams())
        for name, params in ASSOCIATIONS.items():
            m = score(runs, track_sequence, params)
            lines.append(table_row([run, len(runs), f"{m['dontcare']['unique_objects']:.0f}",
                                    name], m))
            print(lines[-1], flush=True)
    if args.docs:
        write_docs("associations", lines, "learned: models/affinity/hermes.npz (its README)")


if __name__ == "__main__":
    main()
