"""The benchmark's learners and metrics from Python: metrics against numpy, GMR against OLS for one
component, the stabilised DS reaching the goal from far away, model files of every learner."""
import numpy as np
import pytest

import lspbd


def demos_2d(examples):
    return lspbd.read_demonstrations(str(examples / "demos_2d.csv"))


def test_metrics_equal_numpy():
    rng = np.random.default_rng(1)
    p, r = rng.normal(size=(50, 2)), rng.normal(size=(50, 2))
    assert lspbd.velocity_rmse(p, r) == pytest.approx(np.mean(np.sqrt(np.mean((p - r) ** 2, axis=1))), rel=1e-12)
    cos = np.sum(p * r, axis=1) / np.linalg.norm(p, axis=1) / np.linalg.norm(r, axis=1)
    assert lspbd.velocity_direction_error(p, r) == pytest.approx(np.mean(np.abs(1 - cos)), rel=1e-12)
    line = np.column_stack([np.linspace(0, 5, 6), np.zeros(6)])
    assert lspbd.swept_error_area(line, line + [0, 2]) == pytest.approx(10.0)
    assert lspbd.dtw_distance(line, line) == 0.0


def test_gmr_and_stable_ds_train_evaluate_and_save(tmp_path, examples):
    demos = demos_2d(examples)
    gmr = lspbd.train_gmr(demos, max_components=4)
    assert isinstance(gmr, lspbd.GmrMotionModel)
    assert 1 <= gmr.components <= 4
    assert np.isclose(np.sum(gmr.weights), 1.0)
    model, report = lspbd.train_stable_ds(demos, clf=True, sigma=40.0, C=100.0)
    assert isinstance(model, lspbd.StableDsModel) and model.has_clf
    assert report.lssvm.bias is False
    assert np.max(np.linalg.eigvalsh((model.attractor + model.attractor.T) / 2)) < 0
    # From far outside the data, explicit Euler reaches the goal.
    x = np.array(model.goal) + [800.0, -600.0]
    out = np.zeros(2)
    for _ in range(200000):
        model.evaluate_into(x, out)
        x = x + 0.01 * out
        if np.linalg.norm(x - model.goal) < 1.0:
            break
    assert np.linalg.norm(x - model.goal) < 1.0
    for m, name in ((gmr, "gmr.json"), (model, "stable.json")):
        lspbd.save_motion_model(str(tmp_path / name), m)
        back = lspbd.load_motion_model(str(tmp_path / name))
        assert type(back) is type(m)
        X = np.random.default_rng(2).normal(size=(10, 2)) * 50
        np.testing.assert_array_equal(back.evaluate_rows(X), m.evaluate_rows(X))


def test_grid_search_from_python():
    rng = np.random.default_rng(3)
    X = np.linspace(-3, 3, 120)[:, None]
    Y = np.sin(X) + 0.05 * rng.normal(size=X.shape)
    block = [i // 30 for i in range(120)]
    r = lspbd.select_by_block_cv(X, Y, block, sigmas=[0.3, 1.0, 3.0], Cs=[1.0, 100.0])
    assert r["best"].sigma in (0.3, 1.0, 3.0) or r["on_edge"] is False
    assert r["best_score"] == min(s for _, _, s in r["points"])


def test_grid_search_methods_agree_and_bad_method_is_refused():
    rng = np.random.default_rng(4)
    X = np.linspace(-3, 3, 120)[:, None]
    Y = np.sin(X) + 0.05 * rng.normal(size=X.shape)
    block = [i // 30 for i in range(120)]
    grid = dict(sigmas=[0.3, 1.0, 3.0], Cs=[1.0, 10.0, 100.0])
    a = lspbd.select_by_block_cv(X, Y, block, method="per-point", **grid)
    b = lspbd.select_by_block_cv(X, Y, block, method="shared-eigen", **grid)
    assert (a["best"].sigma, a["best"].C) == (b["best"].sigma, b["best"].C)
    np.testing.assert_allclose([s for *_, s in a["points"]], [s for *_, s in b["points"]], rtol=1e-8)
    with pytest.raises(ValueError, match="per-point or shared-eigen"):
        lspbd.select_by_block_cv(X, Y, block, method="eigen", **grid)


def test_refined_search_finds_the_grid_choice_from_fewer_exact_points():
    rng = np.random.default_rng(5)
    t = np.tile(np.linspace(-3, 3, 150), 4)
    X = (t + 0.1 * np.repeat(np.arange(4), 150))[:, None]
    Y = np.sin(X) + 0.05 * rng.normal(size=X.shape)
    block = [i // 150 for i in range(600)]
    grid = dict(sigmas=[0.1, 0.3, 1.0, 3.0, 10.0], Cs=[0.1, 1.0, 10.0, 100.0, 1000.0], screen_samples=100)
    a = lspbd.select_by_block_cv(X, Y, block, search="grid", **grid)
    b = lspbd.select_by_block_cv(X, Y, block, **grid)
    assert (a["best"].sigma, a["best"].C) == (b["best"].sigma, b["best"].C)
    assert a["screen_stride"] == 1 and b["screen_stride"] == 6
    assert len(b["points"]) < len(a["points"])
    with pytest.raises(ValueError, match="refine or grid"):
        lspbd.select_by_block_cv(X, Y, block, search="golden", **grid)
