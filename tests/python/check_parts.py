#!/usr/bin/env python3
"""Independent check of a split session with Python's `mcap` package: each part stands alone, and the parts
concatenated are the unbroken message sequence.

For every part given, in order: it must have a summary, a `session` metadata record whose `session_id` is
the same in every part, a schema for every channel it uses, and messages in log-time order. Across parts:
no message time goes backwards at a boundary and no (topic, log_time, sequence, data) repeats. Prints one
JSON line: per part its message count and first and last log time, and for the topic and field given with
--counter the field's values concatenated over the parts, so the caller can compare them with what it
recorded. Exits 1 on any problem.

Usage: python3 tests/python/check_parts.py [--counter TOPIC FIELD] PART.mcap [PART.mcap ...]
"""

import json
import sys

from mcap.reader import make_reader


def main(arguments):
    counter_topic = None
    counter_field = None
    if len(arguments) >= 3 and arguments[0] == "--counter":
        counter_topic, counter_field, arguments = arguments[1], arguments[2], arguments[3:]
    problems = []
    parts = []
    counts = []
    seen = set()
    session_ids = set()
    last_time = None
    for path in arguments:
        with open(path, "rb") as stream:
            reader = make_reader(stream)
            summary = reader.get_summary()
            if summary is None:
                problems.append(f"{path}: no summary")
                continue
            metadata = {record.name: dict(record.metadata) for record in reader.iter_metadata()}
            session = metadata.get("session", {})
            if "session_id" not in session:
                problems.append(f"{path}: no session_id in its session metadata")
            session_ids.add(session.get("session_id"))
            for channel in summary.channels.values():
                if channel.schema_id not in summary.schemas:
                    problems.append(f"{path}: channel {channel.topic} has no schema in this part")
            first = None
            last = None
            number = 0
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                number += 1
                if first is None:
                    first = message.log_time
                if last_time is not None and message.log_time < last_time:
                    problems.append(
                        f"{path}: message at {message.log_time} before the previous one at {last_time}"
                    )
                last_time = message.log_time
                last = message.log_time
                key = (channel.topic, message.log_time, message.sequence, bytes(message.data))
                if key in seen:
                    problems.append(f"{path}: {channel.topic} at {message.log_time} repeats")
                seen.add(key)
                if channel.topic == counter_topic:
                    counts.append(json.loads(message.data)[counter_field])
            parts.append({"path": path, "messages": number, "first": first, "last": last})
    if len(session_ids) > 1:
        problems.append(f"parts name different sessions: {sorted(map(str, session_ids))}")
    print(json.dumps({"parts": parts, "counts": counts, "problems": problems}))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
