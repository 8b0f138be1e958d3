#!/usr/bin/env python3
"""Which pushes end a trial's runs: docs/experiments/fall-causes.md.

Reads the MCAP logs of `station trial --record-dir DIR` (Python's `mcap` package) and prints, for the pushes
after the first 3 s of each run: the net backward impulse in the 1 s up to each push, for the push before a
fall and for every other push; and the gait phase (in eighths of the period) at the first push of each pair
of pushes within 1.5 s, fatal or survived.

    station trial --method hand-tuned --runs 20 --seed 1 --limit 600 --record-dir /tmp/rec_ht
    python3 docs/experiments/fatal_double_pushes.py /tmp/rec_ht
"""
import collections
import glob
import json
import math
import sys

from mcap.reader import make_reader

WINDOW_S = 1.5  # lab::trial::FALL_CAUSE_WINDOW
IMPULSE_WINDOW_S = 1.0
SKIP_S = 3.0  # the stand-up before walking


def read_run(path):
    phase_at, pushes, fall = {}, {}, None
    with open(path, "rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages(topics=["/sim/ground_truth", "/robot/sensors"]):
            record = json.loads(message.data)
            if channel.topic == "/robot/sensors":
                phase = record.get("phase")
                phase_at[record["sequence"]] = phase["index"] if phase else None
                continue
            push = record.get("last_push")
            if push and push["number"] not in pushes:
                pushes[push["number"]] = (push, record["sequence"])
            if record["fallen"] and fall is None:
                fall = record["time_s"]
    return [pushes[number] for number in sorted(pushes)], phase_at, fall


def backward(push):
    return -push["impulse_ns"] * math.cos(math.radians(push["direction_deg"]))


def main(directory):
    fatal, survived = [], []
    pair_phases = {True: collections.Counter(), False: collections.Counter()}
    for path in sorted(glob.glob(f"{directory}/*.mcap")):
        pushes, phase_at, fall = read_run(path)
        for index, (push, _) in enumerate(pushes):
            if push["start_s"] < SKIP_S:
                continue
            recent = [p for p, _ in pushes[: index + 1] if push["start_s"] - p["start_s"] <= IMPULSE_WINDOW_S]
            is_last = index == len(pushes) - 1
            is_fatal = fall is not None and is_last and 0 <= fall - push["start_s"] <= WINDOW_S
            (fatal if is_fatal else survived).append(sum(backward(p) for p in recent))
        for (first, sequence), (second, _) in zip(pushes, pushes[1:]):
            if first["start_s"] < SKIP_S or second["start_s"] - first["start_s"] > WINDOW_S:
                continue
            is_fatal = fall is not None and 0 <= fall - second["start_s"] <= WINDOW_S
            phase = phase_at.get(sequence)
            pair_phases[is_fatal][phase // 4 if phase is not None else None] += 1
    print(f"pushes before a fall: {len(fatal)}; other pushes: {len(survived)}")
    for threshold in (1.0, 1.5, 2.0, 2.5):
        before_falls = sum(1 for value in fatal if value >= threshold)
        others = sum(1 for value in survived if value >= threshold)
        print(f"net backward impulse >= {threshold} N·s in {IMPULSE_WINDOW_S} s: before {before_falls} of "
              f"{len(fatal)} falls, survived {others} times")
    for is_fatal, counts in pair_phases.items():
        label = "fatal" if is_fatal else "survived"
        print(f"pairs within {WINDOW_S} s, {label}: phase eighth of the first push {dict(sorted(counts.items()))}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: fatal_double_pushes.py DIR (the --record-dir of a station trial)")
    main(sys.argv[1])
