"""Readable reprs and short type errors for the compiled module (installed by lspbd/__init__.py).

reprs: every class of _lspbd without its own __repr__ gets one listing its properties, arrays shown by
shape beyond a few entries: `Reproduction(status=converged, final_error=0.98, steps=254, ...)`.

Type errors: pybind11 answers a wrong call with its whole overload list and the call's arguments. Every
function and method is wrapped so that the TypeError says which argument was wrong and what was expected:
`train(): argument 'demos' must be Demonstrations, got str` (the overloads follow, one short line each).
"""
import functools
import numbers
import re

import numpy as np

_MODULE = "lspbd._lspbd."
_MAX_ITEMS = 6


def _short(value, depth):
    if isinstance(value, float):
        return repr(round(value, 6)) if np.isfinite(value) else repr(value)
    if isinstance(value, np.ndarray):
        if value.size <= _MAX_ITEMS:
            return np.array2string(value, precision=4, separator=", ", suppress_small=True).replace("\n", "")
        return "<array %s>" % "x".join(str(n) for n in value.shape)
    if isinstance(value, (list, tuple)):
        if len(value) > 3:
            kinds = sorted({type(v).__name__ for v in value})
            return "[%d x %s]" % (len(value), "|".join(kinds))
        return "[" + ", ".join(_short(v, depth) for v in value) + "]"
    if isinstance(value, dict):
        return "{%d keys}" % len(value) if len(value) > 3 else repr(value)
    if type(value).__module__ == "lspbd._lspbd" and hasattr(type(value), "__members__"):  # a pybind11 enum
        return str(value) if type(value).__str__ is not object.__str__ else type(value).__name__ + "." + value.name
    if type(value).__module__ == "lspbd._lspbd" and type(value).__repr__ is not _repr:
        return repr(value)  # its own repr (LssvmParams)
    if type(value).__module__ == "lspbd._lspbd" and depth > 0:
        return _repr(value, depth - 1)
    if type(value).__module__ == "lspbd._lspbd":
        return type(value).__name__ + "(...)"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _fields(cls):
    out = []
    for klass in reversed(cls.__mro__):
        for name, attr in vars(klass).items():
            if isinstance(attr, property) and not name.startswith("_") and name not in out:
                out.append(name)
    return out


def _repr(self, depth=2):
    parts = []
    for name in _fields(type(self)):
        try:
            value = getattr(self, name)
        except Exception:  # noqa: BLE001 - a property that needs state the object lacks: leave it out
            continue
        if value is None or (isinstance(value, str) and value == ""):
            continue
        parts.append("%s=%s" % (name, _short(value, depth)))
    return "%s(%s)" % (type(self).__name__, ", ".join(parts))


def _readable(sig):
    sig = sig.replace(_MODULE, "")
    sig = re.sub(r"^\(self(: [\w.]+)?(, )?", "(", sig)  # the bound object is not an argument the caller gives
    sig = re.sub(r"numpy\.ndarray\[numpy\.float64\[(\w+), 1\]\]", lambda m: "array[%s floats]" % m.group(1), sig)
    sig = re.sub(r"numpy\.ndarray\[numpy\.float64\[(\w+), (\w+)\](, flags\.\w+)?\]",
                 lambda m: "array[%s x %s floats]" % (m.group(1), m.group(2)), sig)
    sig = re.sub(r"<(\w+)\.(\w+): -?\d+>", r"\1.\2", sig)  # enum defaults
    sig = re.sub(r"<(\w+) object at 0x[0-9a-f]+>", r"\1()", sig)
    return sig


def _signatures(doc, name):
    """The overloads' signatures of a pybind11 docstring, readable (the first line of an overloaded one,
    (*args, **kwargs), is not one of them)."""
    sigs = []
    for line in (doc or "").splitlines():
        m = re.match(r"\s*(?:\d+\. )?%s(\(.*\))(?: -> .*)?$" % re.escape(name), line)
        if m and m.group(1) != "(*args, **kwargs)":
            sigs.append(_readable(m.group(1)))
    return sigs


def _split_params(sig):
    """'(a: int, b: float = 1.0, *, c: str)' -> [(name, type, has_default, keyword_only)]."""
    body, depth, cur, params = sig[1:-1], 0, "", []
    for ch in body + ",":
        if ch == "," and depth == 0:
            if cur.strip():
                params.append(cur.strip())
            cur = ""
            continue
        depth += ch in "[(" and 1 or (ch in "])" and -1 or 0)
        cur += ch
    out, kw_only = [], False
    for p in params:
        if p == "*":
            kw_only = True
            continue
        name, _, rest = p.partition(":")
        typ, _, default = rest.partition("=")
        out.append((name.strip(), typ.strip(), bool(default.strip()), kw_only))
    return out


def _fits(value, typ):
    """Whether pybind11 could plausibly convert `value` to the signature's type `typ`."""
    typ = typ.strip()
    if typ.startswith("Optional["):
        return value is None or _fits(value, typ[9:-1])
    if typ in ("float",):
        return isinstance(value, numbers.Real) and not isinstance(value, bool) or isinstance(value, np.floating)
    if typ in ("int",):
        return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, bool)
    if typ == "bool":
        return isinstance(value, (bool, np.bool_))
    if typ == "str":
        return isinstance(value, str)
    if typ.startswith("os.PathLike") or typ == "os.PathLike":
        return isinstance(value, (str, bytes)) or hasattr(value, "__fspath__")
    if typ.startswith("array["):
        try:
            a = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            return False
        return a.dtype != object
    if typ.startswith("List[") or typ.startswith("list["):
        return isinstance(value, (list, tuple)) and all(_fits(v, typ[5:-1]) for v in value)
    if typ.startswith("Dict[") or typ.startswith("dict"):
        return isinstance(value, dict)
    if typ in ("object", "handle", "Any") or "Callable" in typ:
        return True
    cls = getattr(__import__("lspbd._lspbd", fromlist=["_"]), typ.split("[")[0], None)
    if isinstance(cls, type):
        return isinstance(value, cls)
    return True  # a type we cannot judge: not the culprit


def _kind(value):
    if isinstance(value, np.ndarray):
        return "array of shape %s (%s)" % (value.shape, value.dtype)
    return type(value).__name__


def _explain(name, sigs, args, kwargs):
    """The first argument that fits no overload of the right arity, and what those overloads expected."""
    culprits = []
    for sig in sigs:
        params = _split_params(sig)
        positional = [p for p in params if not p[3]]
        if len(args) > len(positional) or any(k not in [p[0] for p in params] for k in kwargs):
            continue
        given = dict(zip([p[0] for p in positional], args), **kwargs)
        if any(not p[2] and p[0] not in given for p in params):
            continue
        for pname, typ, _, _ in params:
            if pname in given and not _fits(given[pname], typ):
                culprits.append((pname, typ, given[pname]))
                break
    if culprits:
        pname, typ, value = culprits[0]
        return "%s(): argument '%s' must be %s, got %s" % (name, pname, typ, _kind(value))
    got = ", ".join([_kind(a) for a in args] + ["%s=%s" % (k, _kind(v)) for k, v in kwargs.items()])
    return "%s(): no form of it takes (%s)" % (name, got)


def _wrap(fn, name, bound):
    doc = fn.__doc__

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except TypeError as e:
            text = str(e)
            if "incompatible function arguments" not in text and "incompatible constructor arguments" not in text:
                raise
            sigs = _signatures(doc, "__init__" if name == "__init__" else name)
            shown = args[1:] if bound else args
            message = _explain(name if name != "__init__" else type(args[0]).__name__, sigs, shown, kwargs)
            forms = "\n".join("  %s%s" % (name if name != "__init__" else type(args[0]).__name__, s) for s in sigs)
            raise TypeError(message + ("\nexpected one of:\n" + forms if forms else "")) from None

    return wrapper


def _setter(fset, cls, name):
    """A property's setter whose TypeError names the attribute and the type it takes."""
    sigs = _signatures(fset.__doc__, "")

    def setter(self, value):
        try:
            fset(self, value)
        except TypeError as e:
            if "incompatible function arguments" not in str(e):
                raise
            typ = _split_params(sigs[0])[0][1] if sigs and _split_params(sigs[0]) else "another type"
            raise TypeError("%s.%s must be %s, got %s" % (cls, name, typ, _kind(value))) from None

    return setter


def install(module):
    for attr_name, obj in list(vars(module).items()):
        if attr_name.startswith("__"):
            continue
        if callable(obj) and type(obj).__name__ == "builtin_function_or_method":
            setattr(module, attr_name, _wrap(obj, attr_name, bound=False))
        elif isinstance(obj, type) and obj.__module__ == module.__name__ and not issubclass(obj, BaseException):
            if "__repr__" not in vars(obj) and not hasattr(obj, "__members__"):
                obj.__repr__ = _repr
            for meth_name, meth in list(vars(obj).items()):
                if isinstance(meth, property) and meth.fset is not None:
                    setattr(obj, meth_name, property(meth.fget, _setter(meth.fset, obj.__name__, meth_name), meth.fdel,
                                                     meth.__doc__))
                    continue
                if meth_name.startswith("__") and meth_name != "__init__":
                    continue
                if type(meth).__name__ == "instancemethod":
                    setattr(obj, meth_name, _wrap(meth, meth_name, bound=True))
                elif isinstance(meth, staticmethod):
                    setattr(obj, meth_name, staticmethod(_wrap(meth.__func__, meth_name, bound=False)))
