#!/usr/bin/env python3
"""Independent check of the station's MCAP files with Python's `mcap` package (a second implementation).

For every file given: it must have a summary and footer; every channel must be `json` with a `jsonschema`
schema; every message must parse as JSON and validate against its channel's schema; log times must be
Unix-epoch nanoseconds (never zero-based) and the summary's message count must match what was read.
Prints one line per file and exits 1 if any file fails.

Usage: python3 tests/python/check_mcap.py FILE.mcap [FILE.mcap ...]
"""

import json
import sys

import jsonschema
from mcap.reader import make_reader

# 2000-01-01T00:00:00Z: anything earlier is a zero-based time that slipped into the file.
EARLIEST_VALID_NS = 946_684_800_000_000_000


def check_file(path):
    problems = []
    counts = {}
    validators = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is None:
            return [f"{path}: no summary (unfinished file)"], 0
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            if channel.message_encoding != "json":
                problems.append(f"{topic}: message encoding {channel.message_encoding!r}, not json")
                continue
            if schema is None or schema.encoding != "jsonschema":
                problems.append(f"{topic}: schema is not jsonschema")
                continue
            if message.log_time < EARLIEST_VALID_NS:
                problems.append(f"{topic}: log_time {message.log_time} is not an epoch time")
            if message.publish_time < EARLIEST_VALID_NS:
                problems.append(f"{topic}: publish_time {message.publish_time} is not an epoch time")
            validator = validators.get(schema.id)
            if validator is None:
                schema_json = json.loads(schema.data)
                cls = jsonschema.validators.validator_for(schema_json)
                cls.check_schema(schema_json)
                validator = cls(schema_json)
                validators[schema.id] = validator
            try:
                value = json.loads(message.data)
            except ValueError as error:
                problems.append(f"{topic}: message at {message.log_time} is not JSON: {error}")
                continue
            errors = list(validator.iter_errors(value))
            if errors:
                first = errors[0]
                problems.append(
                    f"{topic}: message at {message.log_time} fails schema {schema.name}: "
                    f"{first.message} at {list(first.absolute_path)}"
                )
        statistics = summary.statistics
        total = sum(counts.values())
        if statistics is not None and statistics.message_count != total:
            problems.append(f"summary counts {statistics.message_count} messages, read {total}")
    # One line per kind of problem is enough to act on.
    return problems[:20], sum(counts.values())


def main(paths):
    if not paths:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    failed = 0
    for path in paths:
        try:
            problems, total = check_file(path)
        except Exception as error:  # a file the library cannot read at all is a failure, not a crash
            problems, total = [f"{path}: unreadable: {error}"], 0
        if problems:
            failed += 1
            print(f"FAIL {path}")
            for problem in problems:
                print(f"  {problem}")
        else:
            print(f"ok {path}: {total} messages valid against their schemas")
    print(f"files ok: {len(paths) - failed}; files failed: {failed}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
