#!/usr/bin/env python3
"""An independent LoLA test peer: a stand-in for the NAO's LoLA server, for end-to-end tests of the agent.

Layout source (read, not copied): ros-sports/nao_lola (Apache-2.0), the ROS 2 LoLA client:
  nao_lola_client/include/nao_lola_client/lola_enums.hpp   joint order, Battery/FSR/Touch/RobotConfig order
  nao_lola_client/src/msgpack_parser.cpp                   sensor keys, robot -> client
  nao_lola_client/src/msgpack_packer.cpp (+ .hpp)          actuator keys and array sizes, client -> robot
                                                           (eyes are 8 R, then 8 G, then 8 B values)
  nao_lola_client/include/nao_lola_client/connection.hpp   896-byte sensor messages (MSGPACK_READ_LENGTH)
  nao_lola_sensor_msgs/msg/*.msg, nao_lola_command_msgs/msg/*.msg   units and LED counts
It shares nothing with this repository's Rust codec and imports nothing from the repository: only the
standard library and the `msgpack` package.

Usage:
  lola_peer.py --socket PATH [--period-ms 12]    serve one client at a time on a Unix stream socket
  lola_peer.py --self-test                       check the frames offline, no socket

Serving: binds PATH (a stale file is removed), prints READY, accepts a client, sends one sensor frame
every period and records every reply. Commands on stdin, one a line:
  mark LABEL     markers[LABEL] = time.monotonic()
  fault NAME     extra_key | missing_key | truncated | float_status | split_write | restart_3s |
                 stall_700ms | rate_100hz | gaps_50ms
  end            print one line of JSON (the report) on stdout and exit 0 (also on stdin EOF)
All times are time.monotonic() seconds (CLOCK_MONOTONIC, the clock of Rust's Instant on Linux).
Diagnostics go to stderr; stdout carries only READY and the report.

Report (one JSON line): frames_sent, frames [{t, kind: normal|fault, bytes, conn, fault?}], replies [{t,
conn, frame, latency_ms, full, missing_keys, extra_keys, bad_keys, leg_stiffness_max, leg_stiffness_min,
hip_yaw_pitch_stiffness, position, chest}], decode_errors [{t, conn, message}], markers, faults [{name,
t_command, t_start, t_end, ...}], reconnects, frame_size, period_ms, t_start, t_end, connections,
send_errors, frames_skipped, unknown_commands, summary {per_fault: [...], overall: {...}}.
A reply answers the newest frame sent on its connection before it (`frame`, an index into `frames`).
"""

import argparse
import json
import math
import os
import queue
import select
import socket
import sys
import threading
import time

import msgpack

# ---------------------------------------------------------------------------------------------------
# The LoLA layout (from nao_lola's lola_enums.hpp, msgpack_parser.cpp and msgpack_packer.cpp)
# ---------------------------------------------------------------------------------------------------

FRAME_SIZE = 896  # what LoLA writes each cycle, and what nao_lola reads per receive()
DEFAULT_PERIOD_MS = 12.0  # 83 Hz

# The order of every 25-element joint array.
JOINT_NAMES = (
    "HeadYaw", "HeadPitch",
    "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw",
    "LHipYawPitch",
    "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
    "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw",
    "LHand", "RHand",
)
NUM_JOINTS = len(JOINT_NAMES)
HIP_YAW_PITCH = JOINT_NAMES.index("LHipYawPitch")
# The ten leg joints without the (shared) hip yaw-pitch: LHipRoll..LAnkleRoll, RHipRoll..RAnkleRoll.
LEG_JOINTS = tuple(range(JOINT_NAMES.index("LHipRoll"), JOINT_NAMES.index("RAnkleRoll") + 1))
assert len(LEG_JOINTS) == 10 and HIP_YAW_PITCH not in LEG_JOINTS

# Sensor keys in the order LoLA writes them. (nao_lola reads them into a std::map, so it does not
# fix an order; this is the order SPL teams document, and it gives the byte-stable 896-byte frame.)
SENSOR_KEYS = (
    "Stiffness", "Position", "Temperature", "Current", "Battery", "Accelerometer", "Gyroscope",
    "Angles", "Sonar", "FSR", "Touch", "Status", "RobotConfig",
)

# Battery: nao_lola's enum is {Charge, Current, Status, Temperature}; charge is 0..1 (nao_lola scales
# it to percent), current in A (negative = discharging), status a bitfield sent as a float (bit 0x80 =
# charging, after B-Human), temperature in degC. Many SPL teams read the middle two the other way round
# ([charge, status, current, temperature]). The values here are chosen to mean the same under either
# reading: full charge, status 0 (not charging), 0 A, 30 degC.
BATTERY_FULL = [1.0, 0.0, 0.0, 30.0]

# RobotConfig = [Body_BodyId, Body_Version, Head_FullHeadId, Head_Version]. Real IDs are 20 characters
# (e.g. "P0000073A07S94700012" in nao_lola's parser test); these fill the frame to exactly 896 bytes.
ROBOT_CONFIG = ["PEER-BODY-0000000001", "6.0.0", "PEER-HEAD-0000000001", "6.0.0"]

# The actuator (client -> robot) map: key -> (length, element kind), per nao_lola's MsgpackPacker.
ACTUATOR_LAYOUT = {
    "Position": (NUM_JOINTS, "float"),   # rad, LoLA joint order
    "Stiffness": (NUM_JOINTS, "float"),  # 0..1, LoLA joint order
    "Chest": (3, "float"),               # R, G, B
    "LEar": (10, "float"),               # intensities
    "REar": (10, "float"),
    "LEye": (24, "float"),               # 8 R, then 8 G, then 8 B
    "REye": (24, "float"),
    "LFoot": (3, "float"),               # R, G, B
    "RFoot": (3, "float"),
    "Skull": (12, "float"),              # intensities
    "Sonar": (2, "bool"),                # [left enabled, right enabled]
}

FAULTS = (
    "extra_key", "missing_key", "truncated", "float_status", "split_write",
    "restart_3s", "stall_700ms", "rate_100hz", "gaps_50ms",
)
FRAME_FAULTS = ("extra_key", "missing_key", "truncated", "split_write")  # change one frame
TRUNCATED_BYTES = 500
SPLIT_AT = 400
SPLIT_PAUSE_S = 0.003
RESTART_PAUSE_S = 3.0
STALL_S = 0.7
RATE_FAULTS = {"rate_100hz": (0.010, 2.0), "gaps_50ms": (0.050, 2.0)}  # name -> (period s, duration s)

# The window after each fault in which frames are counted. Long enough that one scheduling stall of the
# test machine (a VM whose host takes a vCPU away for 30 ms costs 2-3 consecutive frames) does not decide the
# 98 % by itself, short enough that every case's window ends before its walk and station loss are over:
# a client deaf for more than about 100 ms after a fault still fails.
SUMMARY_WINDOW_S = 5.0
SUMMARY_REPLY_WITHIN_MS = 50.0
SEND_TIMEOUT_S = 1.0
COMMAND_POLL_S = 0.002  # how often the main loop looks at stdin's commands while it waits for replies


def sensor_map(position, stiffness, float_status=False):
    """One sensor message of an upright, standing NAO, as an ordered dict."""
    return {
        "Stiffness": [float(v) for v in stiffness],
        "Position": [float(v) for v in position],
        "Temperature": [35.0] * NUM_JOINTS,
        "Current": [0.1] * NUM_JOINTS,
        "Battery": list(BATTERY_FULL),
        "Accelerometer": [0.0, 0.0, -9.81],  # m/s^2; standing upright reads -g on z
        "Gyroscope": [0.0, 0.0, 0.0],
        "Angles": [0.0, 0.0],
        "Sonar": [0.5, 0.5],
        # LFoot FL, FR, RL, RR then RFoot FL, FR, RL, RR (kg as LoLA reports them).
        "FSR": [1.2] * 8,
        "Touch": [0.0] * 14,
        "Status": [0.0] * NUM_JOINTS if float_status else [0] * NUM_JOINTS,
        "RobotConfig": list(ROBOT_CONFIG),
    }


def pack(message):
    return msgpack.packb(message, use_single_float=True)


def build_frame(kind, position, stiffness, float_status=False):
    """Returns the bytes of one frame: kind is "normal" or one of FRAME_FAULTS."""
    message = sensor_map(position, stiffness, float_status)
    if kind == "extra_key":
        message["Extra"] = [1.0, 2.0]
    elif kind == "missing_key":
        del message["Gyroscope"]
    data = pack(message)
    if kind == "truncated":
        data = data[:TRUNCATED_BYTES]
    return data


# ---------------------------------------------------------------------------------------------------
# Checking a reply (client -> robot)
# ---------------------------------------------------------------------------------------------------

def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _finite_floats(values, n):
    """The list as floats if it is a list of n finite numbers, else None."""
    if not isinstance(values, (list, tuple)) or len(values) != n:
        return None
    if not all(_is_number(v) and math.isfinite(v) for v in values):
        return None
    return [float(v) for v in values]


def check_reply(message):
    """Checks one decoded reply. Returns (fields for the report, position or None, stiffness or None)."""
    keys = set(message.keys())
    expected = set(ACTUATOR_LAYOUT)
    missing = sorted(expected - keys)
    extra = sorted(str(k) for k in keys - expected)
    bad = []
    for key, (length, kind) in ACTUATOR_LAYOUT.items():
        if key not in message:
            continue
        value = message[key]
        if kind == "bool":
            ok = (isinstance(value, (list, tuple)) and len(value) == length
                  and all(isinstance(v, bool) for v in value))
        else:
            ok = _finite_floats(value, length) is not None
        if not ok:
            bad.append(key)
    position = _finite_floats(message.get("Position"), NUM_JOINTS)
    stiffness = _finite_floats(message.get("Stiffness"), NUM_JOINTS)
    chest = _finite_floats(message.get("Chest"), 3)
    fields = {
        "full": not missing and not extra and not bad,
        "missing_keys": missing,
        "extra_keys": extra,
        "bad_keys": bad,
        "leg_stiffness_max": round(max(stiffness[i] for i in LEG_JOINTS), 5) if stiffness else None,
        "leg_stiffness_min": round(min(stiffness[i] for i in LEG_JOINTS), 5) if stiffness else None,
        "hip_yaw_pitch_stiffness": round(stiffness[HIP_YAW_PITCH], 5) if stiffness else None,
        "position": [round(v, 5) for v in position] if position else None,
        "chest": [round(v, 5) for v in chest] if chest else None,
    }
    return fields, position, stiffness


# ---------------------------------------------------------------------------------------------------
# The peer
# ---------------------------------------------------------------------------------------------------

def log(*args):
    print("lola_peer:", *args, file=sys.stderr, flush=True)


class Peer:
    def __init__(self, path, period_s):
        self.path = path
        self.base_period = period_s
        self.lock = threading.Lock()
        self.stopping = threading.Event()
        self.commands = queue.Queue()

        # Connection state (lock).
        self.conn = None
        self.conn_id = 0          # increments on every accept
        self.accepts = 0
        self.accept_paused_until = 0.0
        self.connections = []     # {t, event, conn}

        # Timeline and records (lock where the accept thread touches them).
        self.frames = []          # {t, kind, bytes, conn, [fault]}
        self.last_frame = None    # index into frames of the newest frame sent
        self.replies = []
        self.decode_errors = []
        self.markers = {}
        self.faults = []
        self.unknown_commands = []
        self.send_errors = []
        self.frames_skipped = 0   # slots with a client that was not reading (socket buffer full)

        # What the client last commanded (echoed back as the measured state).
        self.position = [0.0] * NUM_JOINTS
        self.stiffness = [0.0] * NUM_JOINTS

        # Fault state (main thread only).
        self.pending_frame_faults = []   # fault records waiting for the next delivered frame
        self.float_status = False
        self.float_status_record = None  # waiting for its first frame
        self.stall_until = 0.0
        self.rate_windows = []           # (t_start, t_end, period, name)

        # The reply stream of the current connection (main thread only).
        self.unpacker = None
        self.unpacker_conn = None

        self.listener = None
        self.t0 = time.monotonic()

    # -- threads -----------------------------------------------------------------------------------

    def stdin_thread(self):
        try:
            for line in sys.stdin:
                line = line.strip()
                if line:
                    self.commands.put(line)
        except Exception as e:  # a broken stdin counts as closed
            log("stdin:", e)
        self.commands.put("end")

    def accept_thread(self):
        while not self.stopping.is_set():
            with self.lock:
                want = self.conn is None and time.monotonic() >= self.accept_paused_until
            if not want:
                time.sleep(0.005)
                continue
            try:
                conn, _ = self.listener.accept()
            except socket.timeout:
                continue
            except OSError as e:
                if self.stopping.is_set():
                    break
                log("accept:", e)
                time.sleep(0.05)
                continue
            conn.settimeout(SEND_TIMEOUT_S)
            with self.lock:
                if self.stopping.is_set():
                    conn.close()
                    break
                self.conn_id += 1
                self.accepts += 1
                self.conn = conn
                cid = self.conn_id
                self.connections.append({"t": time.monotonic(), "event": "connected", "conn": cid})
            log("client connected (connection %d)" % cid)

    # -- receiving -------------------------------------------------------------------------------

    def poll_replies(self, timeout):
        """Waits up to `timeout` s for the client's replies and records every one that has arrived.

        The main loop reads the replies itself, right before it sends each frame, instead of a reader
        thread: a reply that is already in the socket when the next frame goes out is then always credited
        to the frame it answers, even when this process was not scheduled for a while (a reader thread woken
        after the main thread would credit it to the new frame, and count the old one as unanswered)."""
        with self.lock:
            conn, cid = self.conn, self.conn_id
        if conn is None:
            if timeout > 0:
                time.sleep(timeout)
            return
        if self.unpacker_conn != cid:
            self.unpacker = msgpack.Unpacker(raw=False, strict_map_key=False)
            self.unpacker_conn = cid
        try:
            readable, _, _ = select.select([conn], [], [], timeout)
        except (OSError, ValueError):  # closed under us (a restart fault)
            return
        while readable:
            try:
                data = conn.recv(65536)
            except OSError as e:
                self.client_gone(conn, cid, "recv error: %s" % e)
                return
            if not data:
                self.client_gone(conn, cid, "closed by client")
                return
            now = time.monotonic()
            self.unpacker.feed(data)
            while True:
                try:
                    obj = next(self.unpacker)
                except StopIteration:
                    break
                except Exception as e:  # malformed MessagePack: the rest of the buffer is lost
                    with self.lock:
                        self.decode_errors.append({
                            "t": now, "conn": cid,
                            "message": "undecodable reply (%s: %r); the read buffer was reset"
                                       % (type(e).__name__, str(e))})
                    self.unpacker = msgpack.Unpacker(raw=False, strict_map_key=False)
                    break
                self.record_reply(obj, now, cid)
            try:
                readable, _, _ = select.select([conn], [], [], 0)
            except (OSError, ValueError):
                return

    def client_gone(self, conn, cid, reason):
        with self.lock:
            if self.conn is conn:
                self.conn = None
                self.connections.append({"t": time.monotonic(), "event": "disconnected",
                                         "conn": cid, "reason": reason})
                log("client gone (connection %d): %s" % (cid, reason))
        try:
            conn.close()
        except OSError:
            pass

    def record_reply(self, obj, now, cid):
        if not isinstance(obj, dict):
            with self.lock:
                self.decode_errors.append({"t": now, "conn": cid,
                                           "message": "reply is not a map but %s" % type(obj).__name__})
            return
        fields, position, stiffness = check_reply(obj)
        with self.lock:
            frame = self.last_frame
            latency = None
            if frame is not None and self.frames[frame]["conn"] == cid:
                latency = round((now - self.frames[frame]["t"]) * 1000.0, 3)
            else:
                frame = None
            if position is not None:
                self.position = position
            if stiffness is not None:
                self.stiffness = stiffness
            reply = {"t": now, "conn": cid, "frame": frame, "latency_ms": latency}
            reply.update(fields)
            self.replies.append(reply)

    # -- sending -----------------------------------------------------------------------------------

    def send_frame(self, content, kind, fault_name=None):
        """Sends one frame to the current client. Returns the frame's index, or None if not sent."""
        with self.lock:
            conn, cid = self.conn, self.conn_id
            if conn is None:
                return None
        # A client that stopped reading fills the socket buffer (about two dozen frames). Then the
        # frame is skipped, not queued, so the timeline never blocks; it is not counted as sent.
        try:
            _, writable, _ = select.select([], [conn], [], 0)
        except (OSError, ValueError):
            writable = []
        if not writable:
            with self.lock:
                self.frames_skipped += 1
            return None
        with self.lock:
            if self.conn is not conn:
                return None
            index = len(self.frames)
            entry = {"t": time.monotonic(), "kind": kind, "bytes": len(content), "conn": cid}
            if fault_name:
                entry["fault"] = fault_name
            # Recorded before the write, so that a reply can never arrive before its frame.
            self.frames.append(entry)
            self.last_frame = index
        try:
            if fault_name == "split_write":
                conn.sendall(content[:SPLIT_AT])
                time.sleep(SPLIT_PAUSE_S)
                conn.sendall(content[SPLIT_AT:])
            else:
                conn.sendall(content)
            return index
        except OSError as e:  # includes socket.timeout: a client that stopped reading
            with self.lock:
                if self.frames and self.frames[-1] is entry:
                    self.frames.pop()
                    self.last_frame = len(self.frames) - 1 if self.frames else None
                self.send_errors.append({"t": time.monotonic(), "conn": cid, "message": str(e)})
                if self.conn is conn:
                    self.conn = None
                    self.connections.append({"t": time.monotonic(), "event": "dropped",
                                             "conn": cid, "reason": "send failed: %s" % e})
            log("send failed (connection %d): %s" % (cid, e))
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            return None

    def current_period(self, t):
        period = self.base_period
        for start, end, p, _ in self.rate_windows:
            if start <= t < end:
                period = p
        return period

    def rate_fault_at(self, t):
        name = None
        for start, end, _, n in self.rate_windows:
            if start <= t < end:
                name = n
        return name

    def tick(self):
        """Sends the frame of one time slot (or nothing, when stalled or nobody is connected)."""
        now = time.monotonic()
        if now < self.stall_until:
            return
        with self.lock:
            position = list(self.position)
            stiffness = list(self.stiffness)
            connected = self.conn is not None
        if not connected:
            return
        fault = self.pending_frame_faults[0] if self.pending_frame_faults else None
        name = fault["name"] if fault else None
        content = build_frame(name or "normal", position, stiffness, self.float_status)
        rate_fault = self.rate_fault_at(now)
        if name:
            kind, label = "fault", name
        elif self.float_status:
            kind, label = "fault", "float_status"
        elif rate_fault:
            kind, label = "fault", rate_fault
        else:
            kind, label = "normal", None
        t_before = time.monotonic()
        index = self.send_frame(content, kind, label)
        if index is None:
            return
        t_after = time.monotonic()
        if fault:
            self.pending_frame_faults.pop(0)
            fault.update({"t_start": t_before, "t_end": t_after, "frame": index, "delivered": True})
        if self.float_status and self.float_status_record is not None:
            self.float_status_record.update({"t_start": t_before, "t_end": t_before, "frame": index,
                                             "delivered": True})
            self.float_status_record = None

    # -- commands ----------------------------------------------------------------------------------

    def handle(self, line):
        """Handles one command line. Returns False on `end`."""
        word, _, rest = line.partition(" ")
        rest = rest.strip()
        now = time.monotonic()
        if word == "end":
            return False
        if word == "mark" and rest:
            self.markers[rest] = now
            return True
        if word == "fault" and rest in FAULTS:
            self.start_fault(rest, now)
            return True
        self.unknown_commands.append({"t": now, "line": line})
        log("unknown command:", line)
        return True

    def start_fault(self, name, now):
        record = {"name": name, "t_command": now, "t_start": now, "t_end": now}
        self.faults.append(record)
        if name in FRAME_FAULTS:
            # Applied to the next frame that is actually delivered; its times are that frame's.
            record.update({"frame": None, "delivered": False})
            self.pending_frame_faults.append(record)
        elif name == "float_status":
            self.float_status = True
            record.update({"frame": None, "delivered": False})
            self.float_status_record = record
        elif name == "restart_3s":
            with self.lock:
                conn = self.conn
                self.conn = None
                self.accept_paused_until = now + RESTART_PAUSE_S
                if conn is not None:
                    self.connections.append({"t": now, "event": "closed_by_peer",
                                             "conn": self.conn_id, "reason": "restart_3s"})
            if conn is not None:
                try:
                    conn.shutdown(socket.SHUT_RDWR)
                    conn.close()
                except OSError:
                    pass
            record["t_end"] = now + RESTART_PAUSE_S  # when accepting resumes
            record["had_client"] = conn is not None
        elif name == "stall_700ms":
            self.stall_until = max(self.stall_until, now + STALL_S)
            record["t_end"] = now + STALL_S
        elif name in RATE_FAULTS:
            period, duration = RATE_FAULTS[name]
            self.rate_windows.append((now, now + duration, period, name))
            record["t_end"] = now + duration
        log("fault", name)

    # -- main loop ---------------------------------------------------------------------------------

    def serve(self):
        if os.path.exists(self.path) or os.path.islink(self.path):
            os.unlink(self.path)
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.listener.bind(self.path)
        self.listener.listen(4)
        self.listener.settimeout(0.05)
        print("READY", flush=True)
        threading.Thread(target=self.stdin_thread, daemon=True).start()
        threading.Thread(target=self.accept_thread, daemon=True).start()

        become_real_time()
        next_t = time.monotonic()
        running = True
        while running:
            # Commands first, then the replies that have arrived, then the frame of the slot when it is due.
            while running:
                try:
                    line = self.commands.get_nowait()
                except queue.Empty:
                    break
                running = self.handle(line)
            if not running:
                break
            self.poll_replies(0)
            now = time.monotonic()
            if now < next_t:
                self.poll_replies(min(next_t - now, COMMAND_POLL_S))
                continue
            slot = next_t
            self.tick()
            now = time.monotonic()
            if now < self.stall_until:
                next_t = self.stall_until
                continue
            next_t = slot + self.current_period(slot)
            # A rate window that just started or ended: do not wait out a slower period.
            next_t = min(next_t, now + self.current_period(now))
            # LoLA's frames come from the robot's hardware clock and never in bursts. A peer scheduled late
            # on a loaded machine must not catch up with two frames a fraction of a millisecond apart: the
            # first would be superseded before any client could answer it, and count as a miss that the
            # client did not make. At least half a period separates two frames.
            next_t = max(next_t, now + 0.5 * self.current_period(now))
        self.finish()

    def finish(self):
        t_end = time.monotonic()
        self.stopping.set()
        with self.lock:
            conn = self.conn
            self.conn = None
        if conn is not None:
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        try:
            self.listener.close()
        except OSError:
            pass
        try:
            os.unlink(self.path)
        except OSError:
            pass
        with self.lock:
            report = self.report(t_end)
        sys.stdout.write(json.dumps(report, separators=(",", ":")) + "\n")
        sys.stdout.flush()

    # -- report ------------------------------------------------------------------------------------

    def report(self, t_end):
        def r6(v):
            return None if v is None else round(v, 6)

        frames = [dict(f, t=r6(f["t"])) for f in self.frames]
        replies = [dict(r, t=r6(r["t"])) for r in self.replies]
        faults = [{k: (r6(v) if k.startswith("t_") else v) for k, v in f.items()} for f in self.faults]
        return {
            "frames_sent": len(self.frames),
            "frames": frames,
            "replies": replies,
            "decode_errors": [dict(e, t=r6(e["t"])) for e in self.decode_errors],
            "markers": {k: r6(v) for k, v in self.markers.items()},
            "faults": faults,
            "reconnects": max(0, self.accepts - 1),
            "frame_size": len(build_frame("normal", [0.0] * NUM_JOINTS, [0.0] * NUM_JOINTS)),
            "period_ms": self.base_period * 1000.0,
            "t_start": r6(self.t0),
            "t_end": r6(t_end),
            "connections": [dict(c, t=r6(c["t"])) for c in self.connections],
            "send_errors": [dict(e, t=r6(e["t"])) for e in self.send_errors],
            "frames_skipped": self.frames_skipped,
            "unknown_commands": [dict(c, t=r6(c["t"])) for c in self.unknown_commands],
            "summary": summarize(self.frames, self.replies, self.decode_errors, self.faults, t_end),
        }


# LoLA runs at real-time priority on the robot, above the client (the agent asks for SCHED_FIFO 40).
PEER_REAL_TIME_PRIORITY = 50


def become_real_time():
    """Run this process's threads (and the ones it starts later) at SCHED_FIFO, as LoLA runs on a robot,
    so that a busy test machine delays the peer's frames less than it delays an ordinary process. Without
    the privilege it says so on stderr and carries on at normal priority."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(PEER_REAL_TIME_PRIORITY))
    except (AttributeError, OSError) as e:
        log("running at normal priority (SCHED_FIFO %d refused: %s)" % (PEER_REAL_TIME_PRIORITY, e))


def percentile(values, p):
    """Nearest-rank percentile of a non-empty list."""
    ordered = sorted(values)
    rank = max(1, math.ceil(p / 100.0 * len(ordered)))
    return ordered[rank - 1]


def window_stats(frames, replies, decode_errors, start, end):
    in_window = [i for i, f in enumerate(frames) if start <= f["t"] < end]
    members = set(in_window)
    answering = [r for r in replies if r["frame"] in members]
    answered = {r["frame"] for r in answering
                if r["latency_ms"] is not None and r["latency_ms"] <= SUMMARY_REPLY_WITHIN_MS}
    latencies = [r["latency_ms"] for r in answering if r["latency_ms"] is not None]
    n = len(in_window)
    return {
        "window_start": round(start, 6),
        "window_end": round(end, 6),
        "frames_sent": n,
        "frames_answered_within_50ms": len(answered),
        "fraction_answered": round(len(answered) / n, 4) if n else None,
        "replies": len(answering),
        "latency_p50_ms": round(percentile(latencies, 50), 3) if latencies else None,
        "latency_p99_ms": round(percentile(latencies, 99), 3) if latencies else None,
        "all_full": all(r["full"] for r in answering) if answering else None,
        "decode_errors": sum(1 for e in decode_errors if start <= e["t"] < end),
    }


def summarize(frames, replies, decode_errors, faults, t_end):
    per_fault = []
    for f in faults:
        entry = {"name": f["name"], "t_end": None if f.get("t_end") is None else round(f["t_end"], 6)}
        if f.get("delivered") is False:
            entry["delivered"] = False
        if f.get("t_end") is not None:
            start = f["t_end"]
            end = start + SUMMARY_WINDOW_S
            entry.update(window_stats(frames, replies, decode_errors, start, end))
            entry["window_complete"] = t_end >= end
        per_fault.append(entry)
    overall = window_stats(frames, replies, decode_errors, float("-inf"), float("inf"))
    del overall["window_start"], overall["window_end"]
    return {"per_fault": per_fault, "overall": overall}


# ---------------------------------------------------------------------------------------------------
# Self-test
# ---------------------------------------------------------------------------------------------------

def self_test():
    zeros = [0.0] * NUM_JOINTS
    frame = build_frame("normal", zeros, zeros)
    assert len(frame) == FRAME_SIZE, "normal frame is %d bytes, not %d" % (len(frame), FRAME_SIZE)
    decoded = msgpack.unpackb(frame, raw=False)
    assert list(decoded) == list(SENSOR_KEYS), list(decoded)
    assert pack(decoded) == frame, "the frame does not round-trip byte for byte"
    lengths = {"Stiffness": 25, "Position": 25, "Temperature": 25, "Current": 25, "Battery": 4,
               "Accelerometer": 3, "Gyroscope": 3, "Angles": 2, "Sonar": 2, "FSR": 8, "Touch": 14,
               "Status": 25, "RobotConfig": 4}
    for key, n in lengths.items():
        assert len(decoded[key]) == n, (key, len(decoded[key]))
    assert all(type(v) is int for v in decoded["Status"])
    assert all(type(v) is str for v in decoded["RobotConfig"])
    assert abs(decoded["Accelerometer"][2] + 9.81) < 1e-5
    # Every float is a float32 (0xca) and every status a positive fixint: count the float markers.
    n_floats = sum(n for k, n in lengths.items() if k not in ("Status", "RobotConfig"))
    assert frame.count(b"\xca") >= n_floats
    assert msgpack.packb(1.5, use_single_float=True)[0] == 0xCA

    # Any commanded values keep the size (float32s are always 5 bytes).
    odd = [(-1.0) ** i * (i + 0.123) for i in range(NUM_JOINTS)]
    assert len(build_frame("normal", odd, [1.0] * NUM_JOINTS)) == FRAME_SIZE
    print("normal: %d bytes, %d keys, round-trips" % (len(frame), len(decoded)))

    for name in FRAME_FAULTS + ("float_status",):
        if name == "float_status":
            data = build_frame("normal", zeros, zeros, float_status=True)
        else:
            data = build_frame(name, zeros, zeros)
        note = ""
        if name == "truncated":
            assert len(data) == TRUNCATED_BYTES
            try:
                msgpack.unpackb(data)
                raise AssertionError("a truncated frame decoded")
            except (ValueError, msgpack.ExtraData):
                pass
        else:
            message = msgpack.unpackb(data, raw=False)
            if name == "extra_key":
                assert "Extra" in message and len(data) > FRAME_SIZE
            elif name == "missing_key":
                assert "Gyroscope" not in message and len(data) < FRAME_SIZE
            elif name == "float_status":
                assert all(type(v) is float for v in message["Status"])
            elif name == "split_write":
                assert len(data) == FRAME_SIZE
                note = " (written as %d + %d bytes, %g ms apart)" % (
                    SPLIT_AT, len(data) - SPLIT_AT, SPLIT_PAUSE_S * 1000)
        print("%s: %d bytes%s" % (name, len(data), note))

    # The reply checker.
    good = {k: ([True, False] if kind == "bool" else [0.5] * n) for k, (n, kind) in ACTUATOR_LAYOUT.items()}
    fields, position, stiffness = check_reply(good)
    assert fields["full"] and position == [0.5] * NUM_JOINTS and stiffness == [0.5] * NUM_JOINTS
    assert fields["leg_stiffness_max"] == 0.5 and fields["hip_yaw_pitch_stiffness"] == 0.5
    stiff = [0.0] * NUM_JOINTS
    stiff[HIP_YAW_PITCH] = 0.9
    for i, j in enumerate(LEG_JOINTS):
        stiff[j] = 0.1 + 0.05 * i
    fields, _, _ = check_reply(dict(good, Stiffness=stiff))
    assert fields["leg_stiffness_min"] == 0.1 and fields["leg_stiffness_max"] == 0.55
    assert fields["hip_yaw_pitch_stiffness"] == 0.9
    bad = dict(good, Extra=1)
    del bad["Skull"]
    bad["Sonar"] = [1.0, 0.0]
    bad["Chest"] = [float("nan"), 0.0, 0.0]
    fields, _, _ = check_reply(bad)
    assert not fields["full"] and fields["missing_keys"] == ["Skull"] and fields["extra_keys"] == ["Extra"]
    assert sorted(fields["bad_keys"]) == ["Chest", "Sonar"] and fields["chest"] is None
    round_trip = msgpack.unpackb(msgpack.packb(good, use_single_float=True), raw=False)
    assert check_reply(round_trip)[0]["full"]
    print("reply checker: ok")

    # The summary on a made-up timeline: frames every 12 ms, replies 2 ms later to every other one.
    frames = [{"t": 10.0 + 0.012 * i, "kind": "normal", "bytes": FRAME_SIZE, "conn": 1} for i in range(500)]
    replies = [{"t": f["t"] + 0.002, "frame": i, "latency_ms": 2.0, "full": True}
               for i, f in enumerate(frames) if i % 2 == 0]
    replies.append({"t": frames[0]["t"] + 0.003, "frame": 0, "latency_ms": 3.0, "full": False})
    s = summarize(frames, replies, [], [{"name": "stall_700ms", "t_end": 10.0}], 20.0)["per_fault"][0]
    assert s["frames_sent"] == 417 and s["frames_answered_within_50ms"] == 209, s
    assert s["all_full"] is False and s["latency_p50_ms"] == 2.0 and s["window_complete"]
    print("summary: ok")
    print("self-test OK")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--socket", help="path of the Unix stream socket to listen on")
    parser.add_argument("--period-ms", type=float, default=DEFAULT_PERIOD_MS,
                        help="sensor frame period (default 12 ms)")
    parser.add_argument("--self-test", action="store_true", help="check the frames offline and exit")
    args = parser.parse_args()
    if args.self_test:
        self_test()
        return 0
    if not args.socket:
        parser.error("--socket PATH is required (or --self-test)")
    if not args.period_ms > 0:
        parser.error("--period-ms must be positive")
    Peer(args.socket, args.period_ms / 1000.0).serve()
    return 0


if __name__ == "__main__":
    sys.exit(main())
