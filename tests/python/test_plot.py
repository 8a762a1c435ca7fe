"""The plotting module works headless and returns Figures."""
import matplotlib
import numpy as np
import pytest

import lspbd
import lspbd.plot as plot


def test_streamlines_of_a_learned_field(examples):
    demos = lspbd.read_demonstrations(str(examples / "demos_2d.csv"))
    model = lspbd.train(demos, type="ds1", sigma=60, C=1000)
    fig = plot.streamlines(model, demos)
    assert isinstance(fig, matplotlib.figure.Figure)
    ds2 = lspbd.train(demos, type="ds2", sigma=60, C=1000)
    assert isinstance(plot.streamlines(ds2, demos), matplotlib.figure.Figure)


def test_experiment_figures(tmp_path, examples, cli):
    import subprocess

    subprocess.run([cli, "experiment", "--task", str(examples / "paper_task.yaml"), "--out", str(tmp_path), "--draws",
                    "1"], check=True, capture_output=True)
    made = plot.experiment_figures(str(tmp_path))
    assert len(made) == 5
    for p in made:
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_tune_heat_maps(tmp_path, examples, cli):
    import subprocess

    subprocess.run([cli, "tune", "--task", str(examples / "paper_task.yaml"), "--out", str(tmp_path), "--sigmas",
                    "210,300", "--Cs", "4,16"], check=True, capture_output=True)
    assert isinstance(plot.fig_tune(str(tmp_path)), matplotlib.figure.Figure)
    assert plot.tune_figure(str(tmp_path))[0].endswith("tune_heatmaps.png")


def _has_legend(fig):
    return bool(fig.legends) or any(ax.get_legend() is not None for ax in fig.axes)


def _goal_markers(ax):
    return [tuple(np.ravel(line.get_xdata())) + tuple(np.ravel(line.get_ydata())) for line in ax.get_lines()
            if line.get_marker() == "*"]


def test_experiment_figures_have_legends_units_and_the_real_goal(tmp_path, examples, cli):
    """Each experiment figure has a legend and units on its axes; the goal star stands at the task's goal,
    which results.json carries (moved here to a non-zero goal, so that drawing the origin would fail)."""
    import json
    import subprocess

    subprocess.run([cli, "experiment", "--task", str(examples / "paper_task.yaml"), "--out", str(tmp_path), "--draws",
                    "1", "--figures", "off"], check=True, capture_output=True)
    assert not (tmp_path / "figures").exists(), "--figures off draws nothing"
    results = json.load(open(tmp_path / "results.json"))
    assert results["geometry"]["goal"] == [0, 0, 0], "the paper task's goal is its frame's origin"
    results["geometry"]["goal"] = [5.0, -7.0, 3.0]
    figs = [plot.fig_plane(str(tmp_path), results, ["position", "ds2"], ["a", "b"]),
            plot.fig_tremble(str(tmp_path), results), plot.fig_velocity(str(tmp_path), results)]
    for fig in figs:
        assert _has_legend(fig)
        for ax in fig.axes:
            if ax.get_xlabel():
                assert "(" in ax.get_xlabel(), ax.get_xlabel()
            if ax.get_ylabel():
                assert "(" in ax.get_ylabel(), ax.get_ylabel()
    for ax in figs[0].axes:  # the y'-z' plane: the star at (y', z') of the goal
        assert _goal_markers(ax) == [(-7.0, 3.0)]


def test_tune_figure_marks_the_best_cell(tmp_path, examples, cli):
    import json
    import subprocess

    subprocess.run([cli, "tune", "--task", str(examples / "paper_task.yaml"), "--out", str(tmp_path), "--sigmas",
                    "210,300", "--Cs", "4,16"], check=True, capture_output=True)
    assert (tmp_path / "figures" / "tune_heatmaps.png").exists(), "tune draws its figure by default"
    t = json.load(open(tmp_path / "tune.json"))
    fig = plot.fig_tune(str(tmp_path))
    assert _has_legend(fig)
    best = (t["Cs"].index(t["best"]["C"]) - 0.5, t["sigmas"].index(t["best"]["sigma"]) - 0.5)
    for ax in fig.axes[:2]:
        boxes = [p.get_xy() for p in ax.patches]
        assert boxes == [best]


def test_simulation_figure_draws_the_goal_the_run_went_to(tmp_path, examples, cli):
    """A model trained for a goal away from the task frame's origin (train --goal): metrics.json carries
    that goal and the figure's star stands at it, not at the origin."""
    import json
    import subprocess

    m = str(tmp_path / "m.json")
    subprocess.run([cli, "train", "--demos", str(examples / "paper_demos.csv"), "--model-type", "ds2", "--sigma", "300",
                    "--C", "16", "--training-rate", "2", "--no-preprocess", "--goal", "0,-50,-30", "-o", m], check=True, capture_output=True)
    r = subprocess.run([cli, "simulate", "--task", str(examples / "paper_task.yaml"), "--model", m, "--out",
                        str(tmp_path / "sim"), "--t-max", "2", "--figures", "off"], capture_output=True, text=True)
    if r.returncode != 0 and "simulate" in r.stderr and "unknown" in r.stderr.lower():
        pytest.skip("built without the arm layer")
    assert r.returncode == 0, r.stderr
    goal = np.array([0.0, -50.0, -30.0])
    np.testing.assert_allclose(lspbd.load_motion_model(m).goal, goal, rtol=0, atol=1e-9)
    metrics = json.load(open(tmp_path / "sim" / "metrics.json"))
    np.testing.assert_allclose(metrics["goal"], goal, rtol=0, atol=1e-9)
    import matplotlib.pyplot as plt

    plt.close("all")
    kept = plot.plt.close
    plot.plt.close = lambda fig=None: None  # keep the figures simulate_figures draws, to look at them
    try:
        made = plot.simulate_figures(str(tmp_path / "sim"))
    finally:
        plot.plt.close = kept
    figs = [plt.figure(n) for n in plt.get_fignums()]
    assert [p.rsplit("/", 1)[1] for p in made] == ["tool_path.png", "joints.png", "force.png"]
    assert all(_has_legend(f) for f in figs)
    plane = figs[0].axes[1]  # the tool path in the y'-z' plane
    assert _goal_markers(plane) == [(goal[1], goal[2])]
    star3 = [line for line in figs[0].axes[0].get_lines() if line.get_marker() == "*"]
    x, y, z = (np.ravel(v) for v in star3[0].get_data_3d())
    assert (x[0], y[0], z[0]) == (goal[1], goal[2], goal[0])  # plotted as y', z', x'
    plt.close("all")


def test_perception_gives_the_cloud_and_the_perceived_boxes_as_arrays_and_draws_them(examples):
    task = lspbd.load_task(str(examples / "paper_task_seen.yaml"))
    model = lspbd.train(lspbd.task_demonstrations(task), type="ds2", sigma=300, C=16)
    options = lspbd.task_reproduction(task)
    options.t_max = 2.0  # 60 frames: enough for the map to hold both obstacles
    run, seen = lspbd.perceive(task, model, np.array([0.0, -600, -520]), options)
    assert seen.frames >= 55 and len(seen.records) >= 50  # 30 Hz over 2 s, the last arrivals after its end
    last = seen.records[-1]
    assert last.voxels.ndim == 2 and last.voxels.shape[1] == 3 and len(last.voxels) > 10
    centres, sizes, rotations, velocities = plot.perceived_boxes(last)
    assert centres.shape == sizes.shape == velocities.shape and rotations.shape == (len(centres), 3, 3)
    # Each true obstacle's centre is inside a perceived box (the box takes in the shadow behind what is seen),
    # checked here in the box's own axes.
    for o in task.obstacles:
        p = np.asarray(o.shape.center)
        inside = [np.all(np.abs(R.T @ (p - c)) <= s / 2) for c, s, R in zip(centres, sizes, rotations)]
        assert any(inside), o.name
    fig = plot.perception(last, truth=task.obstacles)
    ax = fig.axes[0]
    assert len(ax.lines) >= 12 * len(centres) + len(task.obstacles)  # a box's 12 edges, a star per obstacle
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["occupied voxels", "perceived obstacles", "true obstacles (centres)"]
    matplotlib.pyplot.close(fig)
