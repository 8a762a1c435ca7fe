"""The hardening corpus (issue 18): hostile inputs and invocations, each with the exit code and message
fragment it must give, and nothing written on failure.

    run_corpus.py LSPBD_CLI SOURCE_DIR [PYTHONPATH] [-k SUBSTRING]

Every file tests/hardening/cases/*.py holds CASES, a list of case(...) (see below). Each case runs in a fresh
empty folder (its cwd) holding only its `files`; shared inputs (a trained model, the paper task, a trajectory)
are made once in a fixture folder, named {fix} in the arguments ({ex} = examples/, {models} = models/).
A failing case (exit != 0) must leave its folder as it found it: no output, no temporary file, no log.
Every case must end within its timeout, and say at most MAX_STDERR characters (no field echoed back whole).
"""
import glob
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile

MAX_STDERR = 2000  # a message names the problem; it never repeats a 10 MB field


def case(name, cls, args=None, exit=3, message="", files=None, python=None, absent=(), present=(),
         robot=False, timeout=120, check=None, setup=None, env=None):
    """One case. cls: the issue's class numbers it covers (int or tuple). args: the CLI's arguments (strings,
    with {fix}, {src}, {ex}, {models}); or python: code run by the Python interpreter with the bindings on its path.
    files: name -> str | bytes | callable returning bytes, written into the case's folder first. absent /
    present: names that must not / must exist afterwards (also on success). check(folder) -> "" or a problem.
    setup(folder): makes what files cannot (a FIFO). env: variables set for the run. Never name a shared device such as /dev/null as an output:
    as root, a binary that does not refuse it replaces the machine's /dev/null with a regular file."""
    return dict(name=name, cls=cls if isinstance(cls, tuple) else (cls,), args=args, exit=exit, message=message,
                files=files or {}, python=python, absent=absent, present=present, robot=robot, timeout=timeout,
                check=check, setup=setup, env=env or {})


def listing(folder):
    out = set()
    for root, dirs, files in os.walk(folder):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), folder))
    return out


def make_fixtures(cli, src, fix):
    ex = os.path.join(src, "examples")
    shutil.copy(os.path.join(ex, "paper_task.yaml"), fix)
    shutil.copy(os.path.join(ex, "paper_demos.csv"), fix)
    steps = [
        ["train", "--demos", os.path.join(ex, "demos_2d.csv"), "-o", os.path.join(fix, "m2.json")],
        ["train", "--demos", os.path.join(ex, "paper_demos.csv"), "--model-type", "ds2", "--sigma", "300", "--C", "16",
         "--training-rate", "2", "--no-preprocess", "-o", os.path.join(fix, "m3.json")],
        ["reproduce", "--model", os.path.join(fix, "m3.json"), "--start", "0,-600,-520", "--dt", "0.05",
         "--velocity-field", "40", "-o", os.path.join(fix, "traj.csv")],
    ]
    for s in steps:
        r = subprocess.run([cli, *s], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit("fixture failed: %s\n%s" % (" ".join(s), r.stderr))


def load_cases(here):
    cases = []
    for path in sorted(glob.glob(os.path.join(here, "cases", "*.py"))):
        spec = importlib.util.spec_from_file_location(os.path.basename(path)[:-3], path)
        mod = importlib.util.module_from_spec(spec)
        mod.case = case
        spec.loader.exec_module(mod)
        for c in mod.CASES:
            c["file"] = os.path.basename(path)
            cases.append(c)
    return cases


def run_case(c, cli, src, fix, pypath):
    """"" when the case held, else what went wrong."""
    with tempfile.TemporaryDirectory(prefix="lspbd-hard-") as d:
        for n, content in c["files"].items():
            data = content() if callable(content) else content
            if isinstance(data, str):
                data = data.encode()
            os.makedirs(os.path.dirname(os.path.join(d, n)) or d, exist_ok=True)
            with open(os.path.join(d, n), "wb") as f:
                f.write(data)
        if c["setup"]:
            c["setup"](d)
        before = listing(d)
        subst = dict(fix=fix, cli=cli, src=src, ex=os.path.join(src, "examples"), models=os.path.join(src, "models"))
        env = dict(os.environ, **c["env"])
        if c["python"] is not None:
            env["PYTHONPATH"] = pypath
            code = c["python"]
            for k, v in subst.items():
                code = code.replace("{%s}" % k, v)
            cmd = [sys.executable, "-c", code]
        else:
            cmd = [cli] + [a.format(**subst) for a in c["args"]]
        try:
            r = subprocess.run(cmd, cwd=d, capture_output=True, env=env, timeout=c["timeout"])
        except subprocess.TimeoutExpired:
            return "no end within %d s" % c["timeout"]
        err = r.stderr.decode("utf-8", "replace") + (r.stdout.decode("utf-8", "replace") if c["python"] else "")
        if r.returncode != c["exit"]:
            return "exit %d (want %d): %s" % (r.returncode, c["exit"], err[-600:])
        if c["message"] not in err:
            return "message lacks %r: %s" % (c["message"], err[-600:])
        if len(r.stderr) > MAX_STDERR:
            return "stderr has %d characters (more than %d)" % (len(r.stderr), MAX_STDERR)
        after = listing(d)
        if c["exit"] != 0 and after != before:
            return "the failed command left %s" % sorted(after - before)
        for n in c["absent"]:
            if os.path.lexists(os.path.join(d, n)):
                return "%s exists" % n
        for n in c["present"]:
            if not os.path.exists(os.path.join(d, n)):
                return "%s is missing" % n
        if c["check"]:
            problem = c["check"](d)
            if problem:
                return problem
    return ""


def main():
    argv = sys.argv[1:]
    only = None
    if "-k" in argv:
        i = argv.index("-k")
        only = argv[i + 1]
        del argv[i:i + 2]
    cli, src = os.path.abspath(argv[0]), os.path.abspath(argv[1])
    pypath = os.path.abspath(argv[2]) if len(argv) > 2 else ""
    here = os.path.dirname(os.path.abspath(__file__))
    has_robot = "simulate" in subprocess.run([cli, "--help"], capture_output=True, text=True).stdout
    has_python = bool(pypath) and os.path.isdir(os.path.join(pypath, "lspbd"))
    cases = load_cases(here)
    names = [c["name"] for c in cases]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        sys.exit("duplicate case names: %s" % sorted(dup))
    passed = failed = skipped = 0
    with tempfile.TemporaryDirectory(prefix="lspbd-hard-fix-") as fix:
        make_fixtures(cli, src, fix)
        for c in cases:
            if only and only not in c["name"]:
                continue
            if (c["robot"] and not has_robot) or (c["python"] is not None and not has_python):
                skipped += 1
                continue
            problem = run_case(c, cli, src, fix, pypath)
            if problem:
                failed += 1
                print("FAIL %s [%s, class %s]: %s" % (c["name"], c["file"], ",".join(map(str, c["cls"])), problem))
            else:
                passed += 1
    print("%d passed, %d failed, %d skipped" % (passed, failed, skipped))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
