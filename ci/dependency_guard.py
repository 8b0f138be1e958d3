#!/usr/bin/env python3
"""Fail if a pure crate (`nao`, `control`, `robot`) depends, directly or transitively through normal dependencies, on a
crate that would let it touch the world: an async runtime, the network, the terminal, the gamepad, the log
format or the physics engine; if the station depends on the robot-side `agent` crate; or if the station's
operator path (anything but its command line) imports the `lab` crate.

    python3 ci/dependency_guard.py --manifest-path Cargo.toml   # check a workspace
    python3 ci/dependency_guard.py --self-test                   # prove the guard fails on the fixture

It reads `cargo metadata` (no build), so it sees exactly the graph Cargo resolves.
"""
import argparse
import json
import pathlib
import subprocess
import sys

# The pure crates: the NAO model, the decision core and the robot's own logic. None may reach the world.
PURE_CRATES = ["nao", "control", "robot"]
FORBIDDEN = {"tokio", "quinn", "ratatui", "crossterm", "gilrs", "mcap", "rapier3d"}
# The layers, bottom up: nao, protocol -> control -> robot -> session -> nao-lab -> station, with link, logs,
# calibration and sim beside them and agent (the robot-side binary) on top of robot. No crate may depend,
# by any path, on one above it; in particular the station runs the robot core in-process and never links
# the robot-side agent crate.
FORBIDDEN_EDGES = {
    "station": {"agent"},
    "nao-lab": {"station", "agent"},
    "session": {"station", "nao-lab", "agent"},
    "robot": {"agent", "session", "nao-lab", "station", "sim", "link", "logs"},
    "control": {"robot", "agent", "session", "nao-lab", "station"},
}
HERE = pathlib.Path(__file__).resolve().parent


def metadata(manifest: pathlib.Path) -> dict:
    out = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--manifest-path", str(manifest)],
        capture_output=True, text=True,
    )
    if out.returncode != 0:
        raise SystemExit(f"dependency guard: cargo metadata failed for {manifest}:\n{out.stderr}")
    return json.loads(out.stdout)


def violations(meta: dict, guarded: str, forbidden: set[str], required: bool = True) -> list[str]:
    """Paths from `guarded` to each crate in `forbidden`, following normal dependencies only."""
    packages = {p["id"]: p for p in meta["packages"]}
    nodes = {n["id"]: n for n in meta["resolve"]["nodes"]}
    roots = [pid for pid in meta["workspace_members"] if packages[pid]["name"] == guarded]
    if not roots:
        if required:
            raise SystemExit(f"dependency guard: no crate named '{guarded}' in the workspace")
        return []
    found, seen = [], set()
    stack = [(roots[0], [guarded])]
    while stack:
        pid, path = stack.pop()
        for dep in nodes[pid]["deps"]:
            if not any(kind["kind"] is None for kind in dep["dep_kinds"]):
                continue  # dev- and build-dependencies do not end up in the crate
            name = packages[dep["pkg"]]["name"]
            if name in forbidden:
                found.append(" -> ".join(path + [name]))
            if dep["pkg"] not in seen:
                seen.add(dep["pkg"])
                stack.append((dep["pkg"], path + [name]))
    return sorted(set(found))


def nao_build_has_physics(manifest: pathlib.Path) -> bool:
    """The NAO build of the agent (`--no-default-features`) must not link the physics engine."""
    out = subprocess.run(
        ["cargo", "tree", "--manifest-path", str(manifest), "-p", "agent", "--no-default-features",
         "-e", "normal", "--prefix", "none"],
        capture_output=True, text=True,
    )
    if out.returncode != 0:
        raise SystemExit(f"dependency guard: cargo tree failed for the NAO build of agent:\n{out.stderr}")
    linked = any(line.split(" ")[0] == "rapier3d" for line in out.stdout.splitlines())
    if linked:
        print("dependency guard: the NAO build of 'agent' (--no-default-features) links 'rapier3d'")
    else:
        print("dependency guard: the NAO build of 'agent' (--no-default-features) links no rapier3d")
    return linked


# The station's operator path (UI, pad, link, live sessions) must not import the lab; only the command
# line (which offers the lab's tools as subcommands) and `main` may.
OPERATOR_PATH_EXEMPT = {"cli.rs", "main.rs"}


def operator_path_imports_lab(manifest: pathlib.Path) -> list[str]:
    """Lines of `station/src` outside the command line that name the `lab` crate."""
    source = manifest.parent / "station" / "src"
    if not source.is_dir():
        return []
    found = []
    for path in sorted(source.rglob("*.rs")):
        if path.relative_to(source).as_posix() in OPERATOR_PATH_EXEMPT:
            continue
        for number, line in enumerate(path.read_text().splitlines(), start=1):
            code = line.split("//")[0]
            if "lab::" in code and "nao_lab" not in code:
                found.append(f"{path.relative_to(manifest.parent)}:{number}: {line.strip()}")
    return found


def check(manifest: pathlib.Path) -> int:
    meta = metadata(manifest)
    failed = False
    for line in operator_path_imports_lab(manifest):
        print(f"dependency guard: the station's operator path must not import the lab: {line}")
        failed = True
    if any(package["name"] == "agent" for package in meta["packages"]):
        failed = nao_build_has_physics(manifest) or failed
    rules = [(crate, FORBIDDEN, "is free of") for crate in PURE_CRATES]
    rules += [(crate, forbidden, "does not depend on") for crate, forbidden in FORBIDDEN_EDGES.items()]
    for crate, forbidden, holds in rules:
        bad = violations(meta, crate, forbidden)
        for path in bad:
            print(f"dependency guard: '{crate}' must not depend on '{path.split(' -> ')[-1]}': {path}")
        if not bad:
            print(f"dependency guard: '{crate}' {holds} {', '.join(sorted(forbidden))}")
        failed = failed or bool(bad)
    return 1 if failed else 0


def self_test() -> int:
    fixture = HERE / "fixtures" / "guard-violation" / "Cargo.toml"
    bad = violations(metadata(fixture), "control", FORBIDDEN)
    expected = ["control -> tokio", "control -> wrapper -> rapier3d"]
    if bad != expected:
        print(f"dependency guard self-test FAILED: expected {expected}, got {bad}")
        return 1
    print(f"dependency guard self-test: the fixture is refused as it should be ({'; '.join(bad)})")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--manifest-path", type=pathlib.Path)
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    if args.manifest_path is None:
        parser.error("give --manifest-path or --self-test")
    return check(args.manifest_path)


if __name__ == "__main__":
    sys.exit(main())
