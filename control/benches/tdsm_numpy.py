"""NumPy twin of the Rust TDSM forward pass, for the side-by-side speed comparison.

Reads the JSON written by `cargo bench -p control --bench tdsm -- --export-numpy FILE`, checks that NumPy
gives the same probabilities as Rust for every window, then times one classification at a time (as the
paper's Python ran online, one phase at a time) and prints both figures and their ratio.

Usage: python3 control/benches/tdsm_numpy.py FILE
"""

import json
import sys
import time

import numpy as np


def load(path):
    with open(path) as handle:
        document = json.load(handle)
    phases = []
    for phase in document["phases"]:
        inputs, hidden = phase["inputs"], phase["hidden"]
        phases.append(
            (
                np.array(phase["mean"]),
                np.array(phase["scale"]),
                np.array(phase["hidden_weights"]).reshape(hidden, inputs),
                np.array(phase["hidden_biases"]),
                np.array(phase["output_weights"]).reshape(3, hidden),
                np.array(phase["output_biases"]),
            )
        )
    windows = [np.array(window) for window in document["windows"]]
    return document, phases, windows


def classify(phase, window):
    mean, scale, hidden_weights, hidden_biases, output_weights, output_biases = phase
    hidden = np.tanh(hidden_weights @ ((window - mean) / scale) + hidden_biases)
    scores = output_weights @ hidden + output_biases
    exponentials = np.exp(scores - scores.max())
    return exponentials / exponentials.sum()


def main():
    document, phases, windows = load(sys.argv[1])
    window_phases = document["window_phases"]
    expected = np.array(document["expected"])
    got = np.array([classify(phases[p], w) for p, w in zip(window_phases, windows)])
    worst = float(np.abs(got - expected).max())
    if worst > 1e-9:
        print(f"MISMATCH: NumPy and Rust differ by up to {worst:.3e}")
        sys.exit(1)
    repeats = 20
    started = time.perf_counter()
    for _ in range(repeats):
        for p, w in zip(window_phases, windows):
            classify(phases[p], w)
    numpy_seconds = (time.perf_counter() - started) / (repeats * len(windows))
    rust_seconds = document["rust_seconds_per_classification"]
    print(f"same outputs (largest difference {worst:.2e}) on {len(windows)} windows")
    print(f"NumPy {numpy_seconds * 1e6:.2f} us per classification, Rust {rust_seconds * 1e9:.1f} ns: "
          f"Rust is {numpy_seconds / rust_seconds:.0f}x faster")


if __name__ == "__main__":
    main()
