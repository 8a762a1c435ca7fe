"""lspbd.sklearn: scikit-learn's own estimator checks, results equal to the bindings', and the tutorial's
GridSearchCV example (docs/tutorial.md, section 6) run as written."""
import pathlib
import re
import warnings

import numpy as np
import pytest

sklearn = pytest.importorskip("sklearn")
from sklearn.model_selection import GridSearchCV, KFold  # noqa: E402
from sklearn.utils.estimator_checks import check_estimator  # noqa: E402

import lspbd  # noqa: E402
from lspbd.sklearn import LssvmRegressor, MotionModelEstimator  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_lssvm_regressor_passes_check_estimator():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_estimator(LssvmRegressor())
    skipped = [str(w.message) for w in caught if w.category.__name__ == "SkipTestWarning"]
    assert all("pandas" in s for s in skipped), skipped  # only the pandas checks (no pandas here)


@pytest.mark.parametrize("kind", ["position", "ds1", "ds2"])
def test_motion_model_estimator_passes_check_estimator(kind):
    # No check is tagged to be skipped or expected to fail: a 2-D X is one demonstration, so the suite's
    # (n, 2) arrays are 2-D demonstrations of n samples, and its 1-sample X gets the ValueError it asks for.
    assert not MotionModelEstimator()._get_tags().get("_xfail_checks")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_estimator(MotionModelEstimator(type=kind))
    skipped = [str(w.message) for w in caught if w.category.__name__ == "SkipTestWarning"]
    assert all("pandas" in s for s in skipped), skipped  # only the pandas checks (no pandas here)


def test_motion_model_estimator_reads_a_2d_array_as_one_demonstration():
    demos = lspbd.read_demonstrations(str(ROOT / "examples" / "demos_2d.csv"))
    dt = demos.mean_sampling_period()
    x = np.asarray(demos.demos[0].x)
    est = MotionModelEstimator(type="ds2", sigma=60, C=1000, dt=dt).fit(x)
    one = lspbd.Demonstrations(list(demos.names), [lspbd.Demonstration(dt * np.arange(len(x)), x, 0)])
    ref = lspbd.train(one, type="ds2", sigma=60, C=1000)
    probe = np.array([[-50.0, 20.0, 1.0, 2.0], [10.0, -5.0, 0.0, 0.0]])
    np.testing.assert_array_equal(est.model_.evaluate_rows(probe), ref.evaluate_rows(probe))
    assert est.n_features_in_ == est.dim_ == 2
    # The same demonstration as a list of one, and as an array (1, n_steps, 2): the same model.
    for same in ([x], x[np.newaxis]):
        other = MotionModelEstimator(type="ds2", sigma=60, C=1000, dt=dt).fit(same)
        np.testing.assert_array_equal(other.model_.evaluate_rows(probe), ref.evaluate_rows(probe))
    assert est.reproduce(x).shape == x.shape
    assert not hasattr(est, "predict")  # a reproduction is a function of a whole demonstration, not of a row


@pytest.mark.parametrize("n", [1, 2])
def test_motion_model_estimator_refuses_fewer_than_3_samples(n):
    x = np.arange(2.0 * n).reshape(n, 2)
    with pytest.raises(ValueError, match="demonstration 0 has n_samples = %d; a demonstration needs at least 3" % n):
        MotionModelEstimator(type="ds1").fit(x)
    with pytest.raises(ValueError, match="demonstration 1 has n_samples = %d" % n):
        MotionModelEstimator(type="ds1").fit([np.arange(10.0).reshape(5, 2), x])


def test_lssvm_regressor_equals_the_bindings():
    rng = np.random.default_rng(3)
    X = rng.uniform(-2, 2, (40, 2))
    y = np.sin(X[:, 0]) * X[:, 1]
    est = LssvmRegressor(sigma=0.7, C=50.0).fit(X, y)
    ref = lspbd.Lssvm.fit(X, y.reshape(-1, 1), sigma=0.7, C=50.0)
    Xq = rng.uniform(-2, 2, (7, 2))
    np.testing.assert_array_equal(est.predict(Xq), np.asarray(ref.predict(Xq))[:, 0])
    assert est.predict(Xq).shape == (7,)
    Y = np.c_[y, 2 * y]
    assert LssvmRegressor(sigma=0.7, C=50.0).fit(X, Y).predict(Xq).shape == (7, 2)


def test_lssvm_regressor_grid_search_finds_the_kernel_width():
    # y = sin(3x): a wide kernel (sigma 10) underfits, a narrow one (0.01) cannot interpolate between samples.
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(-2, 2, 80)).reshape(-1, 1)
    y = np.sin(3 * x).ravel()
    search = GridSearchCV(LssvmRegressor(C=1000.0), {"sigma": [0.01, 0.5, 10.0]},
                          cv=KFold(4, shuffle=True, random_state=0)).fit(x, y)
    assert search.best_params_ == {"sigma": 0.5}
    assert search.best_score_ > 0.99


def test_motion_model_estimator_equals_train_and_reproduce():
    demos = lspbd.read_demonstrations(str(ROOT / "examples" / "demos_2d.csv"))
    dt = demos.mean_sampling_period()
    X = [d.x for d in demos.demos]
    est = MotionModelEstimator(type="ds1", sigma=60, C=1000, dt=dt).fit(X)
    # The same model as lspbd.train on demonstrations with t = dt * k.
    same = lspbd.Demonstrations(list(demos.names), [lspbd.Demonstration(dt * np.arange(len(x)), x, k)
                                                    for k, x in enumerate(X)])
    ref = lspbd.train(same, type="ds1", sigma=60, C=1000)
    probe = np.array([[-50.0, 20.0], [10.0, -5.0]])
    np.testing.assert_array_equal(est.model_.evaluate_rows(probe), ref.evaluate_rows(probe))
    # reproduce = the reproduction from each demo's start toward its end, one step per sample.
    out = est.reproduce(X)
    for x, p in zip(X, out):
        assert p.shape == x.shape
        g = lspbd.MotionGenerator(ref, lspbd.ReproductionOptions(dt=dt, goal=x[-1]))
        g.reset(x[0])
        for k in range(1, len(x)):
            g.step()
        np.testing.assert_array_equal(p[-1], g.position)
    # The score is scale-free: each RMS distance as a share of its demonstration's reach.
    rms = [np.sqrt(np.mean(np.sum((p - x) ** 2, axis=1))) / np.max(np.linalg.norm(x - x[-1], axis=1))
           for p, x in zip(out, X)]
    assert est.score(X) == pytest.approx(-np.mean(rms), rel=1e-12)
    # The same demonstrations in metres score the same.
    X_m = [x / 1000 for x in X]
    est_m = MotionModelEstimator(type="ds1", sigma=0.06, C=1000, dt=dt).fit(X_m)
    assert est_m.score(X_m) == pytest.approx(est.score(X), rel=1e-6)


def test_tutorial_grid_search_runs_as_written(monkeypatch, capsys):
    text = (ROOT / "docs" / "tutorial.md").read_text()
    section = text[text.index("## 6. scikit-learn"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(ROOT)
    scope = {}
    exec(compile(code, "docs/tutorial.md section 6", "exec"), scope)
    search = scope["search"]
    # The printed numbers in the tutorial are the real ones.
    assert search.best_params_ == {"C": 10, "sigma": 240}
    assert round(search.best_score_, 2) == -0.16
    assert isinstance(scope["model"], lspbd.LssvmMotionModel)
    assert scope["scores"].shape == (5,) and np.all(scope["scores"] > 0.9)
    assert capsys.readouterr().out.splitlines()[-1] == "LssvmRegressor(C=100.0)"
