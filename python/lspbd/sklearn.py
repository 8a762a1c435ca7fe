"""scikit-learn estimators on the lspbd core, for GridSearchCV, cross_val_score and pipelines.

    from sklearn.model_selection import GridSearchCV
    from lspbd.sklearn import LssvmRegressor, MotionModelEstimator

LssvmRegressor is a plain regressor (X: n_samples x n_features, y: n_samples or n_samples x n_outputs), the
LS-SVM of eq. 3-6. MotionModelEstimator learns a motion model (eq. 1, 2, 7, 8) from demonstrations: a 2-D
array (n_steps, d) is one demonstration (row k = the position at time k dt); several are a list of them, an
array (n_demos, n_steps, d) or an lspbd.Demonstrations, and splitting those leaves whole demonstrations out,
as the paper's leave-one-demonstration-out does. reproduce(X) reproduces each demonstration from its first
position toward its last at its sample times; score(X) is minus the mean RMS distance between them and the
demonstrations (units of the positions; higher is better, 0 is perfect).

Needs scikit-learn (Debian: python3-sklearn).
"""
import numbers

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_array, check_is_fitted

from . import _lspbd

__all__ = ["LssvmRegressor", "MotionModelEstimator"]


def _check_positive(name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value) or value <= 0:
        raise ValueError("%s must be a finite number > 0, got %r" % (name, value))


class LssvmRegressor(RegressorMixin, BaseEstimator):
    """LS-SVM regression with a Gaussian kernel (eq. 3-6).

    sigma: kernel width (eq. 6, same units as X); C: penalty of the errors (eq. 3); bias: fit the bias term b.
    After fit: model_ (an lspbd.Lssvm), n_features_in_, and n_outputs_ (None for a 1-D y).
    """

    def __init__(self, sigma=1.0, C=1.0, bias=True):
        self.sigma = sigma
        self.C = C
        self.bias = bias

    def fit(self, X, y):
        _check_positive("sigma", self.sigma)
        _check_positive("C", self.C)
        X, y = self._validate_data(X, y, dtype=np.float64, multi_output=True, y_numeric=True)
        if X.shape[0] < 2:
            raise ValueError("LssvmRegressor needs at least 2 samples, got n_samples = 1")
        self.n_outputs_ = None if y.ndim == 1 else y.shape[1]
        self.model_ = _lspbd.Lssvm.fit(X, y.reshape(len(y), -1), sigma=float(self.sigma), C=float(self.C),
                                       bias=bool(self.bias))
        return self

    def predict(self, X):
        check_is_fitted(self, "model_")
        X = self._validate_data(X, dtype=np.float64, reset=False)
        out = np.asarray(self.model_.predict(X))
        return out[:, 0] if self.n_outputs_ is None else out

    def _more_tags(self):
        return {"multioutput": True}


def _as_demo_list(X):
    """X (see MotionModelEstimator) -> (list of (n_steps_i, d) float arrays, names or None)."""
    if isinstance(X, _lspbd.Demonstrations):
        return [np.asarray(d.x, dtype=np.float64) for d in X.demos], list(X.names)
    if isinstance(X, (list, tuple)):
        if not X:
            raise ValueError("X is an empty list; expected demonstrations, each an (n_steps, d) array")
        demos = []
        for k, x in enumerate(X):
            x = check_array(np.reshape(x, (len(x), -1)) if np.ndim(x) == 1 else x, dtype=np.float64,
                            input_name="X[%d]" % k)
            demos.append(x)
        if len({x.shape[1] for x in demos}) != 1:
            raise ValueError("X: the demonstrations have different dimensions %s" % sorted({x.shape[1] for x in demos}))
        return demos, None
    # An array (or anything array-like): sklearn's own checks (sparse, complex, NaN, empty) and messages.
    X = check_array(X, dtype=np.float64, allow_nd=True)
    if X.ndim == 2:
        return [X], None  # one demonstration: row k is the position at time k dt
    if X.ndim > 3:
        raise ValueError("X has %d dimensions; expected (n_steps, d) for one demonstration or "
                         "(n_demos, n_steps, d) for several" % X.ndim)
    return list(X), None


class MotionModelEstimator(BaseEstimator):
    """An LS-SVM motion model learned from demonstrations (the same as `lspbd train`).

    type: 'position' (eq. 1), 'ds1' (eq. 2) or 'ds2' (eq. 2, 7, 8); sigma, C: the LS-SVM's (eq. 3, 6);
    dt: the sample period of demonstrations given as arrays, s; stride: train on every stride-th sample;
    tol: the reproductions' convergence tolerance, position units (default: 0.001 x the demos' reach, as
    `lspbd reproduce`).
    After fit: model_ (an lspbd.LssvmMotionModel), dim_ and n_features_in_ (both d).

    X, in fit, reproduce and score, is like lspbd.Demonstration's x: a 2-D array (n_steps, d) is ONE
    demonstration, row k its position at time k dt (n_steps >= 3: eq. 7 differences it twice). Several
    demonstrations are a list of such arrays (their lengths may differ), a 3-D array (n_demos, n_steps, d),
    or an lspbd.Demonstrations; these are what to cross-validate, since splitting them leaves whole
    demonstrations out (the paper's leave-one-demonstration-out). A split of one 2-D array splits a
    demonstration into pieces of itself. y is ignored everywhere: the targets come from the demonstrations.

    There is no predict: a reproduction is a function of a whole demonstration (its start, its goal), not of
    each row on its own, which is what scikit-learn's predict means (check_methods_subset_invariance).
    reproduce(X) gives the reproductions; score(X) measures them.
    """

    def __init__(self, type="ds2", sigma=1.0, C=1.0, dt=0.01, stride=1, tol=None):
        self.type = type
        self.sigma = sigma
        self.C = C
        self.dt = dt
        self.stride = stride
        self.tol = tol

    def _demonstrations(self, demos, names):
        dim = demos[0].shape[1]
        names = names or ["x%d" % (k + 1) for k in range(dim)]
        for k, x in enumerate(demos):
            if len(x) < 3:
                raise ValueError("X: demonstration %d has n_samples = %d; a demonstration needs at least 3 "
                                 "samples (positions at 3 times; eq. 7 differences them twice). One demonstration "
                                 "is an (n_steps, d) array, several a list of them or an (n_demos, n_steps, d) "
                                 "array" % (k, len(x)))
        items = [_lspbd.Demonstration(self.dt * np.arange(len(x)), x, k) for k, x in enumerate(demos)]
        return _lspbd.Demonstrations(names, items)

    def fit(self, X, y=None):
        """Learn from the demonstrations X (y is ignored: the targets come from the demonstrations)."""
        _check_positive("sigma", self.sigma)
        _check_positive("C", self.C)
        _check_positive("dt", self.dt)
        if isinstance(self.stride, bool) or not isinstance(self.stride, numbers.Integral) or self.stride < 1:
            raise ValueError("stride must be a whole number >= 1, got %r" % (self.stride,))
        kind = _lspbd.model_type_from_string(self.type)
        demos = self._demonstrations(*_as_demo_list(X))
        self.model_ = _lspbd.train(demos, _lspbd.TrainOptions(type=kind, sigma=float(self.sigma), C=float(self.C),
                                                              stride=int(self.stride)))
        self.dim_ = self.n_features_in_ = demos.dim
        return self

    def _checked(self, X):
        check_is_fitted(self, "model_")
        demos, _ = _as_demo_list(X)
        if demos[0].shape[1] != self.dim_:
            raise ValueError("X has demonstrations of dimension %d; this model was fitted on dimension %d" %
                             (demos[0].shape[1], self.dim_))
        return demos

    def reproduce(self, X):
        """Each demonstration reproduced from its first position toward its last, at its sample times:
        an array like X for an array, a list of arrays for a list or an lspbd.Demonstrations."""
        out = [self._reproduce(x) for x in self._checked(X)]
        if isinstance(X, np.ndarray) and X.dtype != object:
            return np.stack(out).reshape(np.shape(X))
        return out

    def _reproduce(self, x):
        options = _lspbd.ReproductionOptions(dt=float(self.dt), goal=x[-1],
                                             tol=None if self.tol is None else float(self.tol))
        generator = _lspbd.MotionGenerator(self.model_, options)
        generator.reset(x[0])
        out = np.empty_like(x)
        out[0] = x[0]
        for k in range(1, len(x)):
            generator.step()
            out[k] = generator.position
        return out

    def score(self, X, y=None):
        """Minus the mean over the demonstrations of the RMS distance between each one and its reproduction,
        as a share of the demonstration's reach (its largest distance from its end): the same score for the
        same motion in millimetres or in metres. Higher is better, 0 is perfect."""
        demos = self._checked(X)
        scores = []
        for x in demos:
            reach = float(np.max(np.linalg.norm(x - x[-1], axis=1)))
            rms = np.sqrt(np.mean(np.sum((self._reproduce(x) - x) ** 2, axis=1)))
            scores.append(rms / reach if reach > 0 else rms)
        return -float(np.mean(scores))

    def _more_tags(self):
        return {"requires_y": False, "allow_nan": False}
