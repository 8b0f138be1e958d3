#!/usr/bin/env python3
"""Independent check of the NAO's URDF (nao::urdf) with `yourdfpy`, a URDF reader that shares no code with ours.

Given the URDF, the Rust model's figures (a JSON file the Rust test writes) and optionally a log:

- the URDF parses and validates; its actuated joints (movable, not mimic) are exactly the logs' joints,
  and, with a log, exactly the names on its `/robot/joint_states` messages;
- every joint limit equals the Rust model's (`protocol::limits`), and the links weigh the model's total;
- forward kinematics of the soles at the given poses land where the project's own kinematics
  (`control::gait::kinematics::forward`) put them, to 1e-6 m;
- with a log: the soles composed from the recorded `/robot/transforms` land where yourdfpy puts them for
  the recorded `/robot/joint_states` positions of the same instant, to 1e-6 m.

Prints one `ok` line per check group and exits 1 with the problems otherwise.

Usage: python3 tests/python/check_urdf.py NAO.urdf EXPECTED.json [LOG.mcap]
"""

import json
import sys

import numpy as np
import yourdfpy

TOLERANCE_M = 1e-6


def sole_position(robot, configuration, link, root):
    robot.update_cfg(configuration)
    return robot.get_transform(frame_to=link, frame_from=root)[:3, 3]


def check_model(robot, expected):
    problems = []
    valid = robot.validate()
    if not valid:
        problems.append(f"yourdfpy finds the URDF invalid: {robot.errors}")
    actuated = set(robot.actuated_joint_names)
    names = set(expected["joint_names"])
    if actuated != names:
        problems.append(
            f"actuated joints differ from the logs' joints: only in the URDF {sorted(actuated - names)}, "
            f"only in the logs {sorted(names - actuated)}"
        )
    for name, (lower, upper) in expected["limits"].items():
        joint = robot.joint_map.get(name)
        if joint is None or joint.limit is None:
            problems.append(f"{name}: no joint with a limit in the URDF")
            continue
        if abs(joint.limit.lower - lower) > 1e-9 or abs(joint.limit.upper - upper) > 1e-9:
            problems.append(
                f"{name}: URDF limit {joint.limit.lower}..{joint.limit.upper}, model {lower}..{upper}"
            )
    mass = sum(link.inertial.mass for link in robot.robot.links if link.inertial is not None)
    if abs(mass - expected["total_mass_kg"]) > 1e-9:
        problems.append(f"links weigh {mass} kg, the model {expected['total_mass_kg']} kg")
    worst = 0.0
    for pose in expected["poses"]:
        position = sole_position(robot, pose["joints"], pose["link"], expected["root_link"])
        error = float(np.linalg.norm(position - np.array(pose["position"])))
        worst = max(worst, error)
        if error > TOLERANCE_M:
            problems.append(
                f"{pose['link']} at {pose['name']}: yourdfpy {position.tolist()}, "
                f"project kinematics {pose['position']} ({error:.3g} m apart)"
            )
    return problems, f"{len(actuated)} actuated joints, {mass:.5f} kg, {len(expected['poses'])} poses, worst {worst:.3g} m"


def compose(transforms, root, frame):
    """The pose (4x4) of `frame` in `root` from a foxglove.FrameTransforms message, parent by parent."""
    by_child = {t["child_frame_id"]: t for t in transforms}
    matrix = np.eye(4)
    current = frame
    while current != root:
        t = by_child[current]
        x, y, z, w = (t["rotation"][k] for k in "xyzw")
        rotation = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        step = np.eye(4)
        step[:3, :3] = rotation
        step[:3, 3] = [t["translation"][k] for k in "xyz"]
        matrix = step @ matrix
        current = t["parent_frame_id"]
    return matrix


def check_log(robot, expected, path):
    from mcap.reader import make_reader

    problems = []
    transforms, states = {}, {}
    body_bytes, all_bytes = 0, 0
    with open(path, "rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages():
            all_bytes += len(message.data)
            if channel.topic not in ("/robot/transforms", "/robot/joint_states"):
                continue
            body_bytes += len(message.data)
            value = json.loads(message.data)
            (transforms if channel.topic == "/robot/transforms" else states)[message.log_time] = value
    if not states or not transforms:
        return [f"{path}: no /robot/joint_states or /robot/transforms messages"], ""
    for time, state in states.items():
        if set(state["name"]) != set(robot.actuated_joint_names):
            problems.append(f"{path}: joint_states at {time} name {state['name']}")
            break
    root = expected["root_link"]
    worst, compared = 0.0, 0
    # Every tenth instant is plenty: each one checks the whole chain of both legs.
    for time in sorted(set(states) & set(transforms))[::10]:
        configuration = dict(zip(states[time]["name"], states[time]["position"]))
        for sole in ("l_sole", "r_sole"):
            urdf_position = sole_position(robot, configuration, sole, root)
            recorded = compose(transforms[time]["transforms"], root, sole)[:3, 3]
            error = float(np.linalg.norm(urdf_position - recorded))
            worst = max(worst, error)
            compared += 1
            if error > TOLERANCE_M:
                problems.append(f"{path}: {sole} at {time}: recorded {recorded}, yourdfpy {urdf_position}")
    if compared == 0:
        problems.append(f"{path}: no instant with both transforms and joint states")
    share = 100.0 * body_bytes / max(all_bytes, 1)
    size = f"{body_bytes / max(len(states), 1) / 1000:.1f} kB of JSON per recorded frame, {share:.0f}% of the message bytes"
    return problems, f"{len(states)} joint states, {compared} soles compared, worst {worst:.3g} m; {size}"


def main(arguments):
    if len(arguments) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    robot = yourdfpy.URDF.load(arguments[0], build_scene_graph=True, load_meshes=False)
    with open(arguments[1]) as stream:
        expected = json.load(stream)
    problems, summary = check_model(robot, expected)
    if not problems:
        print(f"ok model: {summary}")
    if len(arguments) == 3:
        log_problems, log_summary = check_log(robot, expected, arguments[2])
        if not log_problems:
            print(f"ok log: {log_summary}")
        problems += log_problems
    for problem in problems:
        print(f"FAIL {problem}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
