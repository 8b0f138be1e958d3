#!/usr/bin/env python3
"""Independent check that an MCAP file's timeline starts at its first message, with Python's `mcap` package.

A viewer (Foxglove) places a file on its timeline from the summary: the statistics' message_start_time and
every chunk index's message_start_time. A chunk that holds no message (only schemas and channels) has
start time 0, which puts the timeline's start in 1970. For every file given: the first message's log_time
must be a Unix-epoch time (after 2000), every chunk index must have
first_log_time <= message_start_time <= message_end_time, and the statistics must start at the first
message. Prints one line per file and exits 1 if any file fails.

Usage: python3 tests/python/check_timeline.py FILE.mcap [FILE.mcap ...]
"""

import sys

from mcap.reader import make_reader

# 2000-01-01T00:00:00Z: anything earlier is a zero-based time, or 1970 on a viewer's timeline.
EARLIEST_VALID_NS = 946_684_800_000_000_000


def check_file(path):
    problems = []
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None:
            return [f"{path}: no summary"]
        first = None
        for _schema, _channel, message in reader.iter_messages(log_time_order=True):
            first = message.log_time
            break
        if first is None:
            return [f"{path}: no messages"]
        if first < EARLIEST_VALID_NS:
            problems.append(f"first message log_time {first} is not an epoch time")
        if not summary.chunk_indexes:
            problems.append("no chunk indexes")
        for number, chunk in enumerate(summary.chunk_indexes):
            if chunk.message_start_time < first:
                problems.append(
                    f"chunk {number} at offset {chunk.chunk_start_offset}: message_start_time "
                    f"{chunk.message_start_time} is before the first message ({first})"
                )
            if chunk.message_end_time < chunk.message_start_time:
                problems.append(f"chunk {number}: ends ({chunk.message_end_time}) before it starts")
        statistics = summary.statistics
        if statistics is None:
            problems.append("no statistics")
        elif statistics.message_start_time != first:
            problems.append(
                f"statistics start at {statistics.message_start_time}, the first message is at {first}"
            )
    return problems[:20]


def main(paths):
    if not paths:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    failed = 0
    for path in paths:
        try:
            problems = check_file(path)
        except Exception as error:  # a file the library cannot read at all is a failure, not a crash
            problems = [f"unreadable: {error}"]
        if problems:
            failed += 1
            for problem in problems:
                print(f"FAIL {path}: {problem}")
        else:
            print(f"ok {path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
