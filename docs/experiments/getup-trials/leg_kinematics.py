"""The NAO leg's forward kinematics as the simulator builds it (sim/src/body.rs: HipYawPitch about the
45-degree axis between y and -z, HipRoll about x, HipPitch, KneePitch and AnklePitch about y, AnkleRoll
about x; thigh 100 mm, tibia 102.9 mm, ankle to sole 45.19 mm), and a solver for the leg angles that put
the sole flat on the ground at a given place relative to the torso origin, for a given torso pitch.

    python3 leg_kinematics.py fk HYP ROLL HIP KNEE ANKLE_PITCH ANKLE_ROLL TORSO_PITCH
    python3 leg_kinematics.py flat TORSO_PITCH SOLE_X SOLE_Y SOLE_Z

Positions are of the left leg, in a frame at the torso origin with world axes (x forward, z up). The
front get-up's wide squat and rising poses (robot/src/executor/getup/keyframes.rs) came from `flat`
(docs/experiments/getup.md). Needs numpy and scipy.
"""
import sys

import numpy as np

THIGH, TIBIA, FOOT_HEIGHT = 0.1, 0.1029, 0.04519
HIP_OFFSET = (0.05, 0.085)
# Left leg joint limits, rad, as protocol/src/limits.rs (HipYawPitch, HipRoll, HipPitch, Knee, AnklePitch, AnkleRoll).
LIMITS = [(-1.145, 0.74), (-0.379, 0.79), (-1.535, 0.484), (-0.092, 2.11), (-1.189, 0.922), (-0.397, 0.769)]


def rotation(axis, angle):
    a = np.array(axis, float)
    a /= np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def leg(q, torso_pitch):
    """Hip, knee, ankle and sole centre positions and the sole's normal (pointing into the ground)."""
    hyp, roll, hip, knee, ankle_pitch, ankle_roll = q
    r = rotation([0, 1, 0], torso_pitch)
    p = r @ np.array([0, HIP_OFFSET[0], -HIP_OFFSET[1]])
    half = 1 / np.sqrt(2)
    r = r @ rotation([0, half, -half], hyp) @ rotation([1, 0, 0], roll) @ rotation([0, 1, 0], hip)
    out = {"hip": p.copy()}
    p = p + r @ [0, 0, -THIGH]
    out["knee"] = p.copy()
    r = r @ rotation([0, 1, 0], knee)
    p = p + r @ [0, 0, -TIBIA]
    out["ankle"] = p.copy()
    r = r @ rotation([0, 1, 0], ankle_pitch) @ rotation([1, 0, 0], ankle_roll)
    out["sole"] = p + r @ [0, 0, -FOOT_HEIGHT]
    out["normal"] = r @ [0, 0, -1]
    return out


def flat(torso_pitch, sole, restarts=30):
    """Leg angles within the limits that put the sole flat at `sole`, least squares from random starts."""
    from scipy.optimize import minimize

    def cost(q):
        f = leg(q, torso_pitch)
        return np.sum((f["normal"] - [0, 0, -1]) ** 2) * 1000 + np.sum((f["sole"] - sole) ** 2) * 1e4

    rng = np.random.default_rng(0)
    starts = [[rng.uniform(a, b) for a, b in LIMITS] for _ in range(restarts)]
    return min((minimize(cost, s, bounds=LIMITS, method="L-BFGS-B") for s in starts), key=lambda r: r.fun)


def sole_tilt_degrees(f):
    return float(np.degrees(np.arccos(min(1.0, -f["normal"][2]))))


if __name__ == "__main__":
    if sys.argv[1] == "fk":
        values = [float(v) for v in sys.argv[2:9]]
        f = leg(values[:6], values[6])
        for name in ["hip", "knee", "ankle", "sole"]:
            print(name, np.round(f[name], 3))
        print("sole tilt from flat, deg: %.1f" % sole_tilt_degrees(f))
    else:
        pitch, x, y, z = (float(v) for v in sys.argv[2:6])
        result = flat(pitch, np.array([x, y, z]))
        f = leg(result.x, pitch)
        print("angles", " ".join("%.3f" % v for v in result.x), "sole", np.round(f["sole"], 3),
              "tilt %.1f deg" % sole_tilt_degrees(f))
