#!/usr/bin/env python3
"""Refused peers, played by an independent QUIC and TLS implementation (aioquic, not the project's quinn
and rustls): a fresh certificate, no certificate, a wrong ALPN, and a paired key speaking an old protocol
version. Each run plays one case and prints one JSON line saying how the agent answered and when.

    quic_refusals.py --make-identity DIR           # writes DIR/certificate.pem, DIR/key.pem; prints its fingerprint
    quic_refusals.py HOST PORT fresh-certificate --identity DIR
    quic_refusals.py HOST PORT no-certificate
    quic_refusals.py HOST PORT wrong-alpn --identity DIR
    quic_refusals.py HOST PORT old-protocol --identity DIR --send HEX   # HEX: the frames to send on the stream
    quic_refusals.py HOST PORT takeover-attempt --identity DIR --send HEX   # a second paired station

The JSON line: {"case", "connected" (the handshake completed as the client sees it: in TLS 1.3 the agent
checks the client's certificate after that), "ms" (from the first packet to the agent's close, or to the
last byte it sent on the stream), "error_code", "reason", "received" (hex of what
the agent sent on the command stream, for old-protocol)}.
"""
import argparse
import asyncio
import datetime
import hashlib
import json
import pathlib
import ssl
import sys
import time

from aioquic.asyncio import connect
from aioquic.asyncio.protocol import QuicConnectionProtocol
from aioquic.quic.configuration import QuicConfiguration
from aioquic.quic.events import ConnectionTerminated
from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import NameOID

ALPN = "nao-station/1"
# Far more than any answer takes; only a peer that never answers reaches it.
DEADLINE_S = 5.0
# How long the old-protocol client listens on the stream after sending.
LISTEN_S = 1.0


def make_identity(directory: pathlib.Path) -> str:
    """A P-256 key and a self-signed certificate, as a station makes them; returns the SHA-256 fingerprint."""
    directory.mkdir(parents=True, exist_ok=True)
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "nao-station")])
    now = datetime.datetime.now(datetime.timezone.utc)
    certificate = (
        x509.CertificateBuilder()
        .subject_name(name)
        .issuer_name(name)
        .public_key(key.public_key())
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - datetime.timedelta(days=1))
        .not_valid_after(now + datetime.timedelta(days=3650))
        .add_extension(x509.SubjectAlternativeName([x509.DNSName("nao-station")]), critical=False)
        .sign(key, hashes.SHA256())
    )
    (directory / "certificate.pem").write_bytes(certificate.public_bytes(serialization.Encoding.PEM))
    (directory / "key.pem").write_bytes(
        key.private_bytes(
            serialization.Encoding.PEM,
            serialization.PrivateFormat.PKCS8,
            serialization.NoEncryption(),
        )
    )
    (directory / "key.pem").chmod(0o600)
    return hashlib.sha256(certificate.public_bytes(serialization.Encoding.DER)).hexdigest()


class Recorder(QuicConnectionProtocol):
    """Keeps the moment and the reason the agent closed the connection."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.terminated = None
        self.terminated_at = None

    def quic_event_received(self, event):
        if isinstance(event, ConnectionTerminated) and self.terminated is None:
            self.terminated = event
            self.terminated_at = time.monotonic()
        super().quic_event_received(event)


async def play(host: str, port: int, case: str, identity: pathlib.Path | None, send: bytes) -> dict:
    configuration = QuicConfiguration(
        is_client=True,
        alpn_protocols=["h3"] if case == "wrong-alpn" else [ALPN],
        idle_timeout=DEADLINE_S,
    )
    # An attacker does not check the agent's certificate; the agent must check ours.
    configuration.verify_mode = ssl.CERT_NONE
    configuration.server_name = "nao-agent"
    if identity is not None:
        configuration.load_cert_chain(identity / "certificate.pem", identity / "key.pem")
    result = {"case": case, "connected": False, "ms": None, "error_code": None, "reason": None,
              "received": ""}
    started = time.monotonic()
    holder = {}

    def create_protocol(*args, **kwargs):
        holder["protocol"] = Recorder(*args, **kwargs)
        return holder["protocol"]

    try:
        async with connect(host, port, configuration=configuration, create_protocol=create_protocol,
                           wait_connected=True) as protocol:
            result["connected"] = True
            if send:
                reader, writer = await protocol.create_stream()
                writer.write(send)
                received = b""
                last = time.monotonic()
                deadline = time.monotonic() + LISTEN_S
                while time.monotonic() < deadline and protocol.terminated is None:
                    try:
                        chunk = await asyncio.wait_for(reader.read(65536), deadline - time.monotonic())
                    except asyncio.TimeoutError:
                        break
                    if not chunk:
                        break
                    received += chunk
                    last = time.monotonic()
                result["received"] = received.hex()
                result["ms"] = round((last - started) * 1e3, 1)
                protocol.close()
            else:
                # In TLS 1.3 the client finishes first; the agent checks our certificate after that.
                try:
                    await asyncio.wait_for(protocol.wait_closed(), DEADLINE_S)
                except asyncio.TimeoutError:
                    result["reason"] = "the agent kept the connection open"
    except ConnectionError:
        pass
    except asyncio.TimeoutError:
        result["reason"] = "no answer"
    protocol = holder.get("protocol")
    if protocol is not None and protocol.terminated is not None and not send:
        result["ms"] = round((protocol.terminated_at - started) * 1e3, 1)
        result["error_code"] = protocol.terminated.error_code
        result["reason"] = protocol.terminated.reason_phrase
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--make-identity", type=pathlib.Path)
    parser.add_argument("host", nargs="?")
    parser.add_argument("port", nargs="?", type=int)
    parser.add_argument("case", nargs="?",
                        choices=["fresh-certificate", "no-certificate", "wrong-alpn", "old-protocol",
                                 "takeover-attempt"])
    parser.add_argument("--identity", type=pathlib.Path)
    parser.add_argument("--send", default="")
    arguments = parser.parse_args()
    if arguments.make_identity is not None:
        print(make_identity(arguments.make_identity))
        return 0
    if arguments.case is None:
        parser.error("HOST PORT CASE, or --make-identity DIR")
    result = asyncio.run(asyncio.wait_for(
        play(arguments.host, arguments.port, arguments.case, arguments.identity,
             bytes.fromhex(arguments.send)),
        DEADLINE_S * 2,
    ))
    print(json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
