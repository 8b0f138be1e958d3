#!/usr/bin/env python3
"""An attacker on the robot's network: unanswered QUIC Initials, built with aioquic (an implementation
independent of the project's quinn link).

Every packet is the first flight of a new connection (a fresh connection ID and a real TLS ClientHello
with the station's ALPN), sent once and never followed up, so the agent would hold a half-open handshake
for each until its timeout. A Retry from the agent is ignored as well.

    quic_flood.py HOST PORT --rate 300 --seconds 10     # prints READY, then one JSON line at the end
    quic_flood.py --self-test                           # builds Initials without sending them

The JSON line: {"sent": N, "seconds": S, "rate": N/S, "distinct_connection_ids": K}.
"""
import argparse
import json
import socket
import ssl
import sys
import time

from aioquic.quic.configuration import QuicConfiguration
from aioquic.quic.connection import QuicConnection

ALPN = "nao-station/1"


def initial(host: str, port: int) -> tuple[bytes, bytes]:
    """The first datagram of a new client connection, and its destination connection ID."""
    configuration = QuicConfiguration(is_client=True, alpn_protocols=[ALPN])
    configuration.verify_mode = ssl.CERT_NONE
    connection = QuicConnection(configuration=configuration)
    now = time.monotonic()
    connection.connect((host, port), now=now)
    datagrams = connection.datagrams_to_send(now=now)
    if not datagrams:
        raise SystemExit("quic_flood: aioquic produced no Initial")
    return datagrams[0][0], connection.original_destination_connection_id


def flood(host: str, port: int, rate: float, seconds: float) -> dict:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setblocking(False)
    print("READY", flush=True)
    start = time.monotonic()
    sent = 0
    ids = set()
    while True:
        now = time.monotonic()
        elapsed = now - start
        if elapsed >= seconds:
            break
        due = int(elapsed * rate) + 1
        while sent < due:
            datagram, connection_id = initial(host, port)
            ids.add(connection_id)
            try:
                sock.sendto(datagram, (host, port))
            except BlockingIOError:
                pass
            sent += 1
        # Drain whatever the agent answers (Retry, Handshake): an attacker never replies.
        try:
            while True:
                sock.recvfrom(65536)
        except BlockingIOError:
            pass
        time.sleep(0.001)
    elapsed = time.monotonic() - start
    return {"sent": sent, "seconds": round(elapsed, 3), "rate": round(sent / elapsed, 1),
            "distinct_connection_ids": len(ids)}


def self_test() -> int:
    first, first_id = initial("127.0.0.1", 47800)
    second, second_id = initial("127.0.0.1", 47800)
    # A QUIC long header with the Initial type (0b00 in bits 4-5) and version 1, padded to >= 1200 bytes.
    assert first[0] & 0xC0 == 0xC0 and (first[0] >> 4) & 0x3 == 0, hex(first[0])
    assert first[1:5] == b"\x00\x00\x00\x01", first[1:5]
    assert len(first) >= 1200, len(first)
    assert first_id != second_id
    print("quic_flood self-test: Initials are well formed and each has its own connection ID")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("host", nargs="?")
    parser.add_argument("port", nargs="?", type=int)
    parser.add_argument("--rate", type=float, default=300.0)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    if args.host is None or args.port is None:
        parser.error("give HOST PORT, or --self-test")
    print(json.dumps(flood(args.host, args.port, args.rate, args.seconds)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
