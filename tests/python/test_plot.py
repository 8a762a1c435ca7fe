"""The plotting module works headless and returns Figures."""
import matplotlib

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
