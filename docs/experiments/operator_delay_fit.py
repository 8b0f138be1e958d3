"""docs/experiments/operator-model-estimator.md: why the one-step residual picks the wrong reaction delay.

For each candidate delay L (in 12 ms frames) it fits the hand c[k] = a*c[k-1] + b*x[k-L] + d on the left hip
pitch of demonstration logs, by least squares and with the instrument x[k-L-1], and prints each fit's
retention, its one-step residual and the output error of the hand simulated from the readings alone. It reads the logs with
Python's `mcap` (ci/requirements.txt), independently of the station's reader, and smooths the torso pitch
with the running mean of 5 as the agent does.

    python3 docs/experiments/operator_delay_fit.py DEMOS/*.mcap
"""

import json
import sys

import numpy as np
from mcap.reader import make_reader


def load(path):
    corrections, pitch = {}, {}
    with open(path, "rb") as stream:
        for _, channel, message in make_reader(stream).iter_messages(
            topics=["/station/inputs", "/robot/sensors"]
        ):
            record = json.loads(message.data)
            if channel.topic == "/station/inputs":
                if record.get("demonstration"):
                    corrections[record["sensor_sequence"]] = record["demonstration"]["left_pitch"]
            else:
                pitch[record["sequence"]] = record["imu"]["angles"]["pitch"]
    sequences = sorted(set(corrections) & set(pitch))
    return np.array([corrections[s] for s in sequences]), np.array([pitch[s] for s in sequences])


def running_mean(values, window=5):
    return np.convolve(values, np.ones(window) / window)[: len(values)]


def simulate(retention, gain, offset, readings):
    out = np.empty_like(readings)
    state = 0.0
    for index, reading in enumerate(readings):
        state = retention * state + gain * reading + offset
        out[index] = state
    return out


def main(paths):
    logs = [load(path) for path in paths]
    for delay in range(14, 27):
        regressors, instruments, targets = [], [], []
        for corrections, pitch in logs:
            smoothed = running_mean(pitch)
            k = np.arange(delay + 2, len(corrections))
            ones = np.ones(len(k))
            regressors.append(np.c_[corrections[k - 1], smoothed[k - delay], ones])
            instruments.append(np.c_[smoothed[k - delay - 1], smoothed[k - delay], ones])
            targets.append(corrections[k])
        x, z, y = np.vstack(regressors), np.vstack(instruments), np.concatenate(targets)
        fits = {
            "least squares": np.linalg.lstsq(x, y, rcond=None)[0],
            "instrument": np.linalg.solve(z.T @ x, z.T @ y),
        }
        for name, (retention, gain, offset) in fits.items():
            if not 0.0 <= retention < 0.99:
                print(f"{delay * 12:4d} ms  {name:13s}  retention {retention:+.3f} (not a lag)")
                continue
            squared, count = 0.0, 0
            for corrections, pitch in logs:
                k = np.arange(delay + 2, len(corrections))
                error = corrections[k] - simulate(retention, gain, offset, running_mean(pitch)[k - delay])
                # The simulated hand starts from rest; leave its first second out.
                squared += float(np.sum(error[80:] ** 2))
                count += len(error) - 80
            one_step = float(np.mean((y - x @ np.array([retention, gain, offset])) ** 2))
            lag_ms = -12.0 / np.log(retention) if retention > 0 else 0.0
            print(
                f"{delay * 12:4d} ms  {name:13s}  retention {retention:.3f} ({lag_ms:5.1f} ms)"
                f"  one-step {one_step:.3e}  output error {squared / count:.3e} rad²"
            )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: operator_delay_fit.py LOG.mcap [LOG.mcap ...]")
    main(sys.argv[1:])
