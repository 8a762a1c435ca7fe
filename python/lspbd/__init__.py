"""lspbd: programming by demonstration with LS-SVM, from Python.

The C++ core (`lspbd._lspbd`) does the work; this package re-exports it and adds `lspbd.plot`.

    import lspbd
    demos = lspbd.read_demonstrations("examples/demos_2d.csv")
    model = lspbd.train(demos, type="ds2", sigma=60, C=1000)
    run = lspbd.reproduce(model, [-120, 60], lspbd.ReproductionOptions(velocity_field=10))
"""
from . import _friendly, _lspbd

_friendly.install(_lspbd)  # readable reprs; a wrong call says which argument and what was expected
from ._lspbd import *  # noqa: E402,F401,F403
from ._lspbd import Error, InputError, InvalidArgument, NumericalError  # noqa: E402,F401

__version__ = "0.1.0"
