#!/usr/bin/env python3
"""An independent LoLA reference encoder/decoder for the golden-byte tests (tests/tests/lola_golden.rs).

It shares no code with the Rust codec: the layout below is written out from the LoLA documentation
(see docs/lola.md and the reference tables), and the bytes come from Python's `msgpack` package with
float32 forced (use_single_float=True), which is what LoLA itself sends.

The Rust side speaks to it in *named* JSON (serde's form of protocol::BodySensors, RobotConfig and
protocol::lola::ActuatorMessage: nested structs with field names), so the mapping from names to LoLA array
positions (joint order, battery layout, FSR order, eye colour blocks) is done independently here.

Usage (stdin: a JSON list, stdout: a JSON list):
  lola_reference.py encode-sensor     [{"sensors": {...}, "config": {...}}, ...] -> ["<hex>", ...]
  lola_reference.py decode-sensor     ["<hex>", ...] -> [{"sensors": {...}, "config": {...}}, ...]
  lola_reference.py encode-actuator   [{...ActuatorMessage...}, ...] -> ["<hex>", ...]
  lola_reference.py decode-actuator   ["<hex>", ...] -> [{...ActuatorMessage...}, ...]
Decoding also checks the bytes are canonical (re-packing gives the same bytes) and, for sensor messages,
the size and key order; any violation exits non-zero with a message on stderr.
"""

import json
import sys

import msgpack

SENSOR_MESSAGE_SIZE = 896

# LoLA joint order for every 25-array, and where each joint lives in the named (serde) form.
JOINTS = [
    ("HeadYaw", ("head_yaw",)),
    ("HeadPitch", ("head_pitch",)),
    ("LShoulderPitch", ("left_arm", "shoulder_pitch")),
    ("LShoulderRoll", ("left_arm", "shoulder_roll")),
    ("LElbowYaw", ("left_arm", "elbow_yaw")),
    ("LElbowRoll", ("left_arm", "elbow_roll")),
    ("LWristYaw", ("left_arm", "wrist_yaw")),
    ("LHipYawPitch", ("hip_yaw_pitch",)),
    ("LHipRoll", ("legs", "left", "hip_roll")),
    ("LHipPitch", ("legs", "left", "hip_pitch")),
    ("LKneePitch", ("legs", "left", "knee_pitch")),
    ("LAnklePitch", ("legs", "left", "ankle_pitch")),
    ("LAnkleRoll", ("legs", "left", "ankle_roll")),
    ("RHipRoll", ("legs", "right", "hip_roll")),
    ("RHipPitch", ("legs", "right", "hip_pitch")),
    ("RKneePitch", ("legs", "right", "knee_pitch")),
    ("RAnklePitch", ("legs", "right", "ankle_pitch")),
    ("RAnkleRoll", ("legs", "right", "ankle_roll")),
    ("RShoulderPitch", ("right_arm", "shoulder_pitch")),
    ("RShoulderRoll", ("right_arm", "shoulder_roll")),
    ("RElbowYaw", ("right_arm", "elbow_yaw")),
    ("RElbowRoll", ("right_arm", "elbow_roll")),
    ("RWristYaw", ("right_arm", "wrist_yaw")),
    ("LHand", ("left_arm", "hand")),
    ("RHand", ("right_arm", "hand")),
]
assert len(JOINTS) == 25

SENSOR_KEY_ORDER = [
    "Stiffness", "Position", "Temperature", "Current", "Battery", "Accelerometer", "Gyroscope",
    "Angles", "Sonar", "FSR", "Touch", "Status", "RobotConfig",
]
# Battery as most teams read it: [charge, status, current, temperature] (a ROS 2 driver swaps the middle two).
BATTERY = ["charge", "status", "current", "temperature"]
FOOT = ["front_left", "front_right", "rear_left", "rear_right"]
CONFIG = ["body_id", "body_version", "head_id", "head_version"]

ACTUATOR_KEY_ORDER = [
    "Position", "Stiffness", "Chest", "LFoot", "RFoot", "LEar", "REar", "LEye", "REye", "Skull", "Sonar",
]
RGB_KEYS = {"Chest": "chest", "LFoot": "left_foot", "RFoot": "right_foot"}
PLAIN_LED_KEYS = {"LEar": "left_ear", "REar": "right_ear", "Skull": "skull"}
EYE_KEYS = {"LEye": "left_eye", "REye": "right_eye"}
LED_LENGTHS = {"Chest": 3, "LFoot": 3, "RFoot": 3, "LEar": 10, "REar": 10, "LEye": 24, "REye": 24, "Skull": 12}


def fail(message):
    sys.stderr.write("lola_reference.py: " + message + "\n")
    sys.exit(1)


def get_path(tree, path):
    for name in path:
        tree = tree[name]
    return tree


def set_path(tree, path, value):
    for name in path[:-1]:
        tree = tree.setdefault(name, {})
    tree[path[-1]] = value


def joints_to_list(named, convert=float):
    return [convert(get_path(named, path)) for _, path in JOINTS]


def list_to_joints(values):
    named = {}
    for value, (_, path) in zip(values, JOINTS):
        set_path(named, path, value)
    return named


def xyz(vector):
    return [float(vector["x"]), float(vector["y"]), float(vector["z"])]


def pack(message):
    return msgpack.packb(message, use_single_float=True)


def check_canonical(raw, message):
    if pack(message) != raw:
        fail("bytes are not canonical float32 MessagePack (re-packing differs)")


def encode_sensor(item):
    sensors, config = item["sensors"], item["config"]
    imu = sensors["imu"]
    fsr = sensors["fsr"]
    message = {
        "Stiffness": joints_to_list(sensors["stiffness"]),
        "Position": joints_to_list(sensors["position"]),
        "Temperature": joints_to_list(sensors["temperature"]),
        "Current": joints_to_list(sensors["current"]),
        "Battery": [float(sensors["battery"][name]) for name in BATTERY],
        "Accelerometer": xyz(imu["accelerometer"]),
        "Gyroscope": xyz(imu["gyroscope"]),
        "Angles": [float(imu["angles"]["roll"]), float(imu["angles"]["pitch"])],
        "Sonar": [float(value) for value in sensors["sonar"]],
        "FSR": [float(fsr[side][name]) for side in ("left", "right") for name in FOOT],
        "Touch": [float(value) for value in sensors["touch"]],
        "Status": joints_to_list(sensors["status"], int),
        "RobotConfig": [config[name] for name in CONFIG],
    }
    raw = pack(message)
    if len(raw) != SENSOR_MESSAGE_SIZE:
        fail("reference sensor message is %d bytes, not %d" % (len(raw), SENSOR_MESSAGE_SIZE))
    return raw


def decode_sensor(raw):
    if len(raw) != SENSOR_MESSAGE_SIZE:
        fail("sensor message is %d bytes, not %d" % (len(raw), SENSOR_MESSAGE_SIZE))
    message = msgpack.unpackb(raw, raw=False)
    if list(message) != SENSOR_KEY_ORDER:
        fail("sensor keys are %s, expected %s" % (list(message), SENSOR_KEY_ORDER))
    check_canonical(raw, message)
    if any(not isinstance(value, int) or not 0 <= value <= 127 for value in message["Status"]):
        fail("Status must be positive fixints")
    fsr = message["FSR"]
    sensors = {
        "imu": {
            "accelerometer": dict(zip("xyz", message["Accelerometer"])),
            "gyroscope": dict(zip("xyz", message["Gyroscope"])),
            "angles": {"roll": message["Angles"][0], "pitch": message["Angles"][1]},
        },
        "position": list_to_joints(message["Position"]),
        "stiffness": list_to_joints(message["Stiffness"]),
        "current": list_to_joints(message["Current"]),
        "temperature": list_to_joints(message["Temperature"]),
        "status": list_to_joints(message["Status"]),
        "fsr": {
            "left": dict(zip(FOOT, fsr[0:4])),
            "right": dict(zip(FOOT, fsr[4:8])),
        },
        "battery": dict(zip(BATTERY, message["Battery"])),
        "touch": message["Touch"],
        "sonar": message["Sonar"],
    }
    return {"sensors": sensors, "config": dict(zip(CONFIG, message["RobotConfig"]))}


def encode_actuator(item):
    message = {}
    if item["position"] is not None:
        message["Position"] = joints_to_list(item["position"])
    if item["stiffness"] is not None:
        message["Stiffness"] = joints_to_list(item["stiffness"])
    leds = item["leds"]
    if leds is not None:
        for key in ACTUATOR_KEY_ORDER:
            if key in RGB_KEYS:
                colour = leds[RGB_KEYS[key]]
                message[key] = [float(colour[name]) for name in ("red", "green", "blue")]
            elif key in PLAIN_LED_KEYS:
                message[key] = [float(value) for value in leds[PLAIN_LED_KEYS[key]]]
            elif key in EYE_KEYS:
                eye = leds[EYE_KEYS[key]]
                message[key] = [float(value) for name in ("red", "green", "blue") for value in eye[name]]
    if item["sonar"] is not None:
        message["Sonar"] = [bool(value) for value in item["sonar"]]
    return pack(message)


def decode_actuator(raw):
    message = msgpack.unpackb(raw, raw=False)
    check_canonical(raw, message)
    unknown = [key for key in message if key not in ACTUATOR_KEY_ORDER]
    if unknown:
        fail("unknown actuator keys %s" % unknown)
    for key, length in LED_LENGTHS.items():
        if key in message and len(message[key]) != length:
            fail("%s has %d values, expected %d" % (key, len(message[key]), length))
    named = {
        "position": list_to_joints(message["Position"]) if "Position" in message else None,
        "stiffness": list_to_joints(message["Stiffness"]) if "Stiffness" in message else None,
        "leds": None,
        "sonar": message.get("Sonar"),
    }
    if any(key in message for key in LED_LENGTHS):
        leds = {}
        for key, name in RGB_KEYS.items():
            values = message.get(key, [0.0] * 3)
            leds[name] = dict(zip(("red", "green", "blue"), values))
        for key, name in PLAIN_LED_KEYS.items():
            leds[name] = message.get(key, [0.0] * LED_LENGTHS[key])
        for key, name in EYE_KEYS.items():
            values = message.get(key, [0.0] * 24)
            leds[name] = {"red": values[0:8], "green": values[8:16], "blue": values[16:24]}
        named["leds"] = leds
    return named


def main():
    if len(sys.argv) != 2:
        fail("usage: lola_reference.py encode-sensor|decode-sensor|encode-actuator|decode-actuator")
    mode = sys.argv[1]
    items = json.load(sys.stdin)
    if mode == "encode-sensor":
        output = [encode_sensor(item).hex() for item in items]
    elif mode == "decode-sensor":
        output = [decode_sensor(bytes.fromhex(item)) for item in items]
    elif mode == "encode-actuator":
        output = [encode_actuator(item).hex() for item in items]
    elif mode == "decode-actuator":
        output = [decode_actuator(bytes.fromhex(item)) for item in items]
    else:
        fail("unknown mode %r" % mode)
    json.dump(output, sys.stdout)


if __name__ == "__main__":
    main()
