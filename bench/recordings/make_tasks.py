#!/usr/bin/python3
"""Writes six realistic 3-D kinesthetic recordings, in millimetres and in metres, for judge.py.

Usage: make_tasks.py [--bin PATH/TO/lspbd] OUT_DIR

Each task is a task file (OUT_DIR/<task>/task.yaml, lengths in mm, 100 Hz) whose demonstrations.generator
draws one path of via points per demonstration with the artefacts of a real recording: hand tremor,
timestamp jitter, sensor noise and sample dropouts of mixed kinds. `lspbd generate-demos` writes
demos_mm.csv from it, and demos_m.csv from the same task with length_scale 0.001 (the same seed: the same
recording in metres). The goal is the task frame's origin; the starts are spread 30-80 mm apart on a
jittered grid across the start direction, and the via points follow a start's offset, less and less
towards the goal.
"""
import argparse
import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import judge  # noqa: E402  (the same measures)

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_BIN = HERE.parent.parent / "build-rec" / "bin" / "lspbd"

# name: base via points (mm; the last is the goal, the origin), demos, speed (mm/s, the generator's mean
# along the path), and the recording's artefacts. Peak speeds come out at 1.5-1.9x the mean speed.
TASKS = {
    "reach": dict(
        via=[[-430, 180, 220], [-300, 130, 170], [-150, 60, 80], [0, 0, 0]],
        demos=9, speed=170, seed=101, tremor=0.3, jitter=0.001, noise=0.1, dropouts=1, spacing=60),
    "pick_over": dict(
        via=[[-420, -60, 20], [-410, -50, 170], [-300, -35, 240], [-120, -15, 230], [-15, 0, 150], [0, 0, 0]],
        demos=13, speed=200, seed=202, tremor=0.5, jitter=0.0015, noise=0.2, dropouts=2, spacing=45),
    "l_corner": dict(
        via=[[-360, 330, 60], [-350, 180, 55], [-340, 40, 45], [-310, 10, 40], [-180, 0, 20], [0, 0, 0]],
        demos=17, speed=140, seed=303, tremor=0.8, jitter=0.002, noise=0.3, dropouts=1, spacing=42),
    "s_curve": dict(
        via=[[-560, -60, 120], [-420, 140, 90], [-260, 120, 60], [-170, -140, 40], [-60, -90, 15], [0, 0, 0]],
        demos=21, speed=250, seed=404, tremor=1.0, jitter=0.0012, noise=0.15, dropouts=2, spacing=40),
    "wide_arc": dict(
        via=[[0, -560, 120], [-290, -490, 95], [-440, -290, 70], [-370, -90, 35], [-160, 20, 15], [0, 0, 0]],
        demos=11, speed=280, seed=505, tremor=0.4, jitter=0.0018, noise=0.25, dropouts=1, spacing=70),
    "hairpin": dict(
        via=[[-520, 130, 140], [-260, 90, 90], [-40, 70, 50], [90, 45, 25], [100, -30, 12], [50, -45, 5], [0, 0, 0]],
        demos=15, speed=190, seed=606, tremor=0.6, jitter=0.0016, noise=0.2, dropouts=2, spacing=48),
}


def start_offsets(count, spacing, normal, rng):
    """count offsets on a jittered grid in the plane across `normal`, neighbours about `spacing` apart."""
    normal = normal / np.linalg.norm(normal)
    a = np.cross(normal, [0.0, 0.0, 1.0])
    if np.linalg.norm(a) < 1e-6:
        a = np.cross(normal, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    cols = int(np.ceil(np.sqrt(count)))
    rows = int(np.ceil(count / cols))
    cells = [(i, j) for i in range(rows) for j in range(cols)][:count]
    out = []
    for i, j in cells:
        u = (j - (cols - 1) / 2) * spacing + rng.uniform(-0.12, 0.12) * spacing
        v = (i - (rows - 1) / 2) * spacing + rng.uniform(-0.12, 0.12) * spacing
        out.append(u * a + v * b)
    return np.array(out)


def demo_paths(spec, rng):
    via = np.array(spec["via"], dtype=float)
    seg = np.linalg.norm(np.diff(via, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)]) / seg.sum()  # arc fraction of each via point
    weight = (1 - s) ** 1.5  # a start's offset carried along, gone at the goal
    offsets = start_offsets(spec["demos"], spec["spacing"], via[1] - via[0], rng)
    return [via + w[:, None] * off[None, :] for off, w in zip(offsets, [weight] * len(offsets))]


def fmt(p):
    return "[" + ", ".join(f"{v:.1f}" for v in p) + "]"


def task_yaml(name, spec, paths, demos_file, length_scale=None):
    lines = [
        f"# {name}: a realistic kinesthetic recording for bench/recordings/judge.py (bench/recordings/make_tasks.py).",
        "# Lengths in mm, time in s; the goal is the task frame's origin.",
        f"name: recordings-{name}",
        "tool: {diameter: 60}",
        "starts:",
        "  list:",
    ]
    lines += [f"    - {fmt(p[0])}" for p in paths]
    lines += [
        "model: {type: stable-ds1}",
        "demonstrations:",
        f"  file: {demos_file}",
        "  generator:",
        f"    seed: {spec['seed']}",
        "    rate: 100",
        f"    speed: {spec['speed']}",
        "    speed_variation: 0.3",
        "    ramp: 0.7",
        "    via_jitter: [6, 6, 4]",
        f"    noise: {spec['noise']}",
        "    tremble: [3, 1.5]",
        "    tremble_duration: 0.5",
        "    hold: 0.4",
        f"    tremor: {spec['tremor']}",
        f"    timestamp_jitter: {spec['jitter']}",
        f"    dropouts: {spec['dropouts']}",
        "    dropout_samples: [3, 15]",
        "    dropout_kind: mixed",
        "    spike_offset: [25, 150]",
    ]
    if length_scale is not None:
        lines.append(f"    length_scale: {length_scale}")
    lines.append("    paths:")
    lines += ["      - [" + ", ".join(fmt(v) for v in p) + "]" for p in paths]
    return "\n".join(lines) + "\n"


def describe(path):
    """Demos, reach (the largest distance from the mean end) and peak speed, as judge.py measures them."""
    demos, _ = judge.read_demos(path)
    goal = np.mean([X[-1] for _, X in demos], axis=0)
    reach = max(np.linalg.norm(X - goal, axis=1).max() for _, X in demos)
    threshold = 3 * np.percentile(np.concatenate([judge.step_speeds(t, X) for t, X in demos]), 99)
    speeds, _ = judge.recorded_kinematics(demos, threshold)
    return len(demos), reach, speeds.max()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(DEFAULT_BIN), help="lspbd binary (default: build-rec/bin/lspbd)")
    ap.add_argument("out", help="output folder")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    for name, spec in TASKS.items():
        rng = np.random.default_rng(spec["seed"])
        paths = demo_paths(spec, rng)
        folder = out / name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "task.yaml").write_text(task_yaml(name, spec, paths, "demos_mm.csv"))
        subprocess.run([a.bin, "generate-demos", "--task", str(folder / "task.yaml"), "-o",
                        str(folder / "demos_mm.csv")], check=True, stderr=subprocess.DEVNULL)
        # The same recording in metres: the same seed, every position x 0.001 at output.
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", dir=folder, delete=False) as f:
            f.write(task_yaml(name, spec, paths, "demos_m.csv", length_scale=0.001))
        try:
            subprocess.run([a.bin, "generate-demos", "--task", f.name, "-o", str(folder / "demos_m.csv")],
                           check=True, stderr=subprocess.DEVNULL)
        finally:
            os.unlink(f.name)
        n, reach, peak = describe(folder / "demos_mm.csv")
        print(f"{name}: {n} demos, reach {reach:.0f} mm, peak speed {peak:.0f} mm/s -> {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
