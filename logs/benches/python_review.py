#!/usr/bin/env python3
"""The same review operations as logs/benches/review_hour.rs, with Python's `mcap` reader, for a side-by-
side figure: open (read the summary), and seek (the sensor frames of the 3.5 s before a far position, read
through the chunk indexes). Prints one JSON line of medians in milliseconds.

Usage: python3 logs/benches/python_review.py FILE.mcap [ROUNDS]
"""

import json
import statistics
import sys
import time

from mcap.reader import make_reader

WINDOW_NS = 3_500_000_000


def main(path, rounds):
    opens = []
    seeks = []
    frames = 0
    for round_number in range(rounds):
        started = time.perf_counter()
        stream = open(path, "rb")
        reader = make_reader(stream)
        summary = reader.get_summary()
        opens.append((time.perf_counter() - started) * 1e3)
        start = summary.statistics.message_start_time
        span = summary.statistics.message_end_time - start
        position = start + span * (3 + round_number % 5) // 8
        started = time.perf_counter()
        frames = sum(
            1
            for _ in reader.iter_messages(
                topics=["/robot/sensors"], start_time=position - WINDOW_NS, end_time=position + 1
            )
        )
        seeks.append((time.perf_counter() - started) * 1e3)
        stream.close()
    print(
        json.dumps(
            {
                "open_ms": statistics.median(opens),
                "seek_ms": statistics.median(seeks),
                "frames_per_seek": frames,
                "rounds": rounds,
            }
        )
    )


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 5)
