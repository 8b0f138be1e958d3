#!/usr/bin/env python3
"""Write the fuzz seed corpus: valid LoLA frames built by the independent reference encoder
(tests/python/lola_reference.py), so the fuzzer starts from the real layout. Run from the repository root:
python3 fuzz/make_corpus.py
"""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))
import lola_reference as lola  # noqa: E402


def joints(values):
    return lola.list_to_joints(values)


def sensors(offset):
    return {
        "imu": {
            "accelerometer": {"x": 0.12 + offset, "y": -0.34, "z": -9.81},
            "gyroscope": {"x": 0.01, "y": -0.02, "z": 0.03 * offset},
            "angles": {"roll": 0.05, "pitch": -0.07},
        },
        "position": joints([-1.0 + i * 0.08 + offset for i in range(25)]),
        "stiffness": joints([1.0 - i / 32.0 for i in range(25)]),
        "current": joints([0.01 * i for i in range(25)]),
        "temperature": joints([30.0 + i for i in range(25)]),
        "status": joints([i % 4 for i in range(25)]),
        "fsr": {
            "left": dict(zip(lola.FOOT, [0.1, 0.2, 0.3, 0.4])),
            "right": dict(zip(lola.FOOT, [0.5, 0.6, 0.7, 0.8])),
        },
        "battery": {"charge": 0.87, "status": 3.0, "current": -1.25, "temperature": 35.5},
        "touch": [float(i % 2) for i in range(14)],
        "sonar": [0.5, 2.55],
    }


CONFIG = {"body_id": "P0000074A05S94800013", "body_version": "6.0.0",
          "head_id": "20411S0000000000001Z", "head_version": "6.0.0"}


def leds():
    rgb = {"red": 1.0, "green": 0.5, "blue": 0.25}
    eye = {"red": [1.0] * 8, "green": [0.5] * 8, "blue": [0.0] * 8}
    return {"chest": rgb, "left_foot": rgb, "right_foot": rgb, "left_ear": [0.5] * 10,
            "right_ear": [0.5] * 10, "left_eye": eye, "right_eye": eye, "skull": [1.0] * 12}


def write(target, name, data):
    directory = os.path.join(os.path.dirname(__file__), "corpus", target)
    os.makedirs(directory, exist_ok=True)
    with open(os.path.join(directory, name), "wb") as file:
        file.write(data)


def main():
    write("lola_sensor", "upright", lola.encode_sensor({"sensors": sensors(0.0), "config": CONFIG}))
    write("lola_sensor", "moved", lola.encode_sensor({"sensors": sensors(0.25), "config": CONFIG}))
    stand = joints([0.0] * 25)
    write("lola_actuator", "full", lola.encode_actuator(
        {"position": stand, "stiffness": joints([0.8] * 25), "leds": leds(), "sonar": [True, False]}))
    write("lola_actuator", "position_stiffness", lola.encode_actuator(
        {"position": stand, "stiffness": joints([0.8] * 25), "leds": None, "sonar": None}))
    write("lola_actuator", "sonar_only", lola.encode_actuator(
        {"position": None, "stiffness": None, "leds": None, "sonar": [True, True]}))


if __name__ == "__main__":
    main()
