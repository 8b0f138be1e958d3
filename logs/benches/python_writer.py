#!/usr/bin/env python3
"""The peer for the recorder benchmark: Python's `mcap` writer (zstd chunks) on the same messages.

Input: a JSON-lines file whose first line is {"topic", "schema_name", "schema"} and whose other lines are
the messages as JSON objects (what the Rust bench recorded). The messages are parsed into Python objects
first; the timed part is what the Rust recorder does per message: JSON-encode, then write, then finish.
Prints one JSON object: {"messages", "seconds", "messages_per_second", "bytes"}.

Usage: python3 logs/benches/python_writer.py INPUT.jsonl OUTPUT.mcap
"""

import json
import sys
import time

from mcap.writer import CompressionType, Writer


def main(input_path, output_path):
    with open(input_path, "r", encoding="utf-8") as stream:
        header = json.loads(stream.readline())
        messages = [json.loads(line) for line in stream if line.strip()]
    start = time.perf_counter()
    with open(output_path, "wb") as output:
        writer = Writer(output, compression=CompressionType.ZSTD)
        writer.start(profile="", library="python-mcap bench")
        schema_id = writer.register_schema(
            name=header["schema_name"],
            encoding="jsonschema",
            data=json.dumps(header["schema"]).encode(),
        )
        channel_id = writer.register_channel(
            topic=header["topic"], message_encoding="json", schema_id=schema_id
        )
        base = 1_767_225_600_000_000_000
        for index, message in enumerate(messages):
            log_time = base + index * 1_000
            writer.add_message(
                channel_id=channel_id,
                log_time=log_time,
                data=json.dumps(message, separators=(",", ":")).encode(),
                publish_time=log_time,
                sequence=index,
            )
        writer.finish()
    seconds = time.perf_counter() - start
    with open(output_path, "rb") as output:
        size = len(output.read())
    print(
        json.dumps(
            {
                "messages": len(messages),
                "seconds": seconds,
                "messages_per_second": len(messages) / seconds,
                "bytes": size,
            }
        )
    )


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1], sys.argv[2])
