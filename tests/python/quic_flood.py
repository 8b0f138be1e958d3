#!/usr/bin/env python3
"""An attacker on the robot's network: unanswered QUIC Initials, built with aioquic (an implementation
independent of the project's quinn link).

Every packet is the first flight of a new connection (a fresh connection ID and a real TLS ClientHello
with the station's ALPN), sent once and never followed up, so the agent would hold a half-open handshake
for each until its timeout. A Retry from the agent is ignored as well.

    quic_flood.py HOST PORT --rate 300 --seconds 10     # prints READY, then one JSON line at the end
    quic_flood.py HOST PORT --rate 1000 --pregenerate --refused-rate 100 --seconds 20
    quic_flood.py --self-test                           # builds Initials without sending them

--pregenerate builds every Initial before READY, so a rate beyond what Python can build live (a TLS
ClientHello each) is still reached. --refused-rate adds complete handshakes with a fresh self-signed
client certificate the agent has never paired with, each refused by the agent's verifier.

The JSON line: {"sent": N, "seconds": S, "rate": N/S, "distinct_connection_ids": K, "refused_attempts": R}.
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


def stranger_certificate(directory: str) -> tuple[str, str]:
    """A fresh self-signed certificate and key (PEM files), as an unpaired station would present."""
    import datetime
    import os

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "stranger")])
    now = datetime.datetime.now(datetime.timezone.utc)
    certificate = (x509.CertificateBuilder().subject_name(name).issuer_name(name).public_key(key.public_key())
                   .serial_number(x509.random_serial_number()).not_valid_before(now)
                   .not_valid_after(now + datetime.timedelta(days=1)).sign(key, hashes.SHA256()))
    cert_path, key_path = os.path.join(directory, "stranger.pem"), os.path.join(directory, "stranger-key.pem")
    with open(cert_path, "wb") as out:
        out.write(certificate.public_bytes(serialization.Encoding.PEM))
    with open(key_path, "wb") as out:
        out.write(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                    serialization.NoEncryption()))
    return cert_path, key_path


def refused_handshakes(host: str, port: int, rate: float, source: str, stop_at: float, counts: dict) -> None:
    """Complete handshakes with an unpaired certificate at `rate` per second, from `source`, until
    `stop_at`; counts attempts and outcomes into `counts` as it goes."""
    import asyncio
    import tempfile

    from aioquic.asyncio.protocol import QuicConnectionProtocol

    async def one(configuration: QuicConfiguration) -> None:
        loop = asyncio.get_running_loop()
        connection = QuicConnection(configuration=configuration)
        transport, protocol = await loop.create_datagram_endpoint(
            lambda: QuicConnectionProtocol(connection), local_addr=(source, 0))
        try:
            protocol.connect((host, port))
            await asyncio.wait_for(protocol.wait_connected(), 2.0)
            await asyncio.wait_for(protocol.wait_closed(), 2.0)
            counts["closed_by_agent"] += 1
        except (ConnectionError, asyncio.TimeoutError):
            counts["refused"] += 1
        finally:
            transport.close()

    async def run() -> None:
        with tempfile.TemporaryDirectory() as directory:
            cert, key = stranger_certificate(directory)
            configuration = QuicConfiguration(is_client=True, alpn_protocols=[ALPN], idle_timeout=1.0)
            configuration.verify_mode = ssl.CERT_NONE
            configuration.load_cert_chain(cert, key)
            tasks = set()
            start = time.monotonic()
            while time.monotonic() < stop_at:
                due = int((time.monotonic() - start) * rate) + 1
                while counts["attempts"] < due:
                    task = asyncio.ensure_future(one(configuration))
                    tasks.add(task)
                    task.add_done_callback(tasks.discard)
                    counts["attempts"] += 1
                await asyncio.sleep(0.002)
            await asyncio.gather(*tasks, return_exceptions=True)

    asyncio.run(run())


def flood(host: str, port: int, rate: float, seconds: float, pregenerate: bool = False,
          refused_rate: float = 0.0, source: str = "0.0.0.0") -> dict:
    import threading

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((source, 0))
    sock.setblocking(False)
    pool = [initial(host, port) for _ in range(int(rate * seconds) + 1)] if pregenerate else []
    refused = {"attempts": 0, "refused": 0, "closed_by_agent": 0}
    if refused_rate > 0:
        stop_at = time.monotonic() + seconds
        worker = threading.Thread(
            target=refused_handshakes, args=(host, port, refused_rate, source, stop_at, refused), daemon=True)
        worker.start()
    else:
        worker = None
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
            datagram, connection_id = pool[sent] if sent < len(pool) else initial(host, port)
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
    if worker is not None:
        worker.join(timeout=5)
    return {"sent": sent, "seconds": round(elapsed, 3), "rate": round(sent / elapsed, 1),
            "distinct_connection_ids": len(ids), "refused_attempts": refused["attempts"],
            "refused_outcomes": {"refused": refused["refused"], "closed_by_agent": refused["closed_by_agent"]}}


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
    parser.add_argument("--pregenerate", action="store_true")
    parser.add_argument("--refused-rate", type=float, default=0.0)
    parser.add_argument("--source", default="0.0.0.0",
                        help="source address (an attacker elsewhere on the network: 127.0.0.2 on loopback)")
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    if args.host is None or args.port is None:
        parser.error("give HOST PORT, or --self-test")
    print(json.dumps(flood(args.host, args.port, args.rate, args.seconds, args.pregenerate, args.refused_rate,
                           args.source)),
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
