#!/usr/bin/python3
"""Issue 20 part 5: the CLI helps a new user. Mistyped commands and options get the nearest names; ranges
are stated; the named slips (a YAML task as demonstrations, interleaved rows, a position model given to
simulate, an unreachable start) say what to do; every command's --help ends with an example that works;
the bash completion completes commands and options.

    test_cli_usability.py LSPBD_CLI EXAMPLES_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile

cli, examples = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
failures = []


def run(*args, cwd=None):
    return subprocess.run([cli, *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def expect(args, code, *fragments, cwd=None):
    r = run(*args, cwd=cwd)
    missing = [f for f in fragments if f not in r.stderr]
    if r.returncode != code or missing:
        failures.append("lspbd %s: exit %d (want %d), stderr lacks %s:\n%s" %
                        (" ".join(args), r.returncode, code, missing, r.stderr))
    return r


tmp = tempfile.mkdtemp()
try:
    os.symlink(examples, os.path.join(tmp, "examples"))
    # Suggestions by edit distance, before any missing required option is reported.
    expect(["trian"], 2, "unknown command 'trian'. Did you mean 'train'?")
    expect(["reprodcue", "--model", "m.json"], 2, "Did you mean 'reproduce'?")
    expect(["lssvm", "fitt"], 2, "unknown command 'lssvm fitt'. Did you mean 'lssvm fit'?")
    expect(["train", "--demo", "examples/demos_2d.csv", "-o", "m.json"], 2,
           "unknown option '--demo' of 'lspbd train'. Did you mean '--demos'?")
    expect(["reproduce", "--start=1,2", "--modle", "m.json"], 2, "Did you mean '--model'?")
    expect(["train", "--demos", "examples/demos_2d.csv", "--sigmaa", "3", "-o", "m.json"], 2,
           "Did you mean '--sigma'?")
    expect(["xyzzy"], 2, "unknown command 'xyzzy'. (lspbd --help lists the commands)")
    # A value that looks like an option is not checked as one.
    expect(["reproduce", "--model", "missing.json", "--start", "-120,60", "-o", "r.csv"], 3, "missing.json")
    # Ranges stated.
    expect(["train", "--demos", "examples/demos_2d.csv", "--stride", "0", "-o", "m.json"], 2,
           "--stride: '0' is not a whole number from 1 to 2147483647")
    expect(["train", "--demos", "examples/demos_2d.csv", "--training-rate", "-1", "-o", "m.json"], 2,
           "--training-rate: '-1' is not a number >= 0 Hz")
    expect(["experiment", "--task", "examples/paper_task.yaml", "--draws", "0", "--out", "x"], 2,
           "--draws: '0' is not a whole number from 1 to 1000")
    # A YAML task as demonstrations.
    expect(["train", "--demos", "examples/paper_task.yaml", "-o", "m.json"], 3,
           "a YAML file (a task?) where demonstrations are expected", "a task goes to --task",
           "lspbd generate-demos --task FILE -o demos.csv", cwd=tmp)
    # Two demos' rows interleaved.
    lines = open(os.path.join(examples, "demos_2d.csv")).read().splitlines()
    one = [l for l in lines[1:] if l.startswith("1,")]
    two = [l for l in lines[1:] if l.startswith("2,")]
    with open(os.path.join(tmp, "interleaved.csv"), "w") as f:
        f.write("\n".join([lines[0]] + [r for pair in zip(one, two) for r in pair]) + "\n")
    expect(["train", "--demos", "interleaved.csv", "-o", "m.json"], 3,
           "interleaved.csv line 4: the rows of demo 1 resume after rows of demo 2", "interleaved",
           "sort by demo, then t", cwd=tmp)
    # Nothing written on these errors.
    if os.path.exists(os.path.join(tmp, "m.json")):
        failures.append("m.json written by a failing command")

    # The arm: a position model given to simulate, and a start the arm reaches only beyond its joint limits
    # (it was reported as missed by 6.8e-13 mm).
    if "simulate" in run("--help").stdout:
        for kind in ("position", "ds2"):
            r = run("train", "--demos", "examples/paper_demos.csv", "--model-type", kind, "--no-check", "-o",
                    kind + ".json", cwd=tmp)
            if r.returncode != 0:
                failures.append("training the %s model: %s" % (kind, r.stderr))
        expect(["simulate", "--task", "examples/paper_task.yaml", "--model", "position.json", "--out", "sim",
                "--figures", "off"], 3, "position.json: a position-recursion model (eq. 1)",
               "train one with `lspbd train --model-type ds2`", cwd=tmp)
        r = expect(["simulate", "--task", "examples/paper_task.yaml", "--model", "ds2.json", "--start", "0,-100,-520",
                    "--out", "sim", "--figures", "off"], 3,
                   "start (0, -100, -520) of the task frame", "the arm reaches it only beyond its joint limits",
                   "its limits are", "give a --start closer to the demonstrations' starts", cwd=tmp)
        if "e-1" in r.stderr:
            failures.append("the unreachable start still reports a distance of ~0 mm: %s" % r.stderr)
        expect(["simulate", "--task", "examples/paper_task.yaml", "--model", "ds2.json", "--start", "0,-600,2000",
                "--out", "sim", "--figures", "off"], 3, "the nearest pose misses it by", " mm and ", cwd=tmp)
        if os.path.exists(os.path.join(tmp, "sim")):
            failures.append("simulate wrote sim/ on a failure")

    # --help: an example per command, and the cheap ones run as printed (from a folder with examples/).
    top = run("--help").stdout
    commands = [l.split()[0] for l in top.split("Subcommands:")[1].split("\n\n")[0].splitlines() if l.strip()]
    paths = []
    for c in commands:
        sub = run(c, "--help").stdout
        paths.append([c])
        if "Subcommands:" in sub:
            paths += [[c, l.split()[0]] for l in sub.split("Subcommands:")[1].split("\n\n")[0].splitlines()
                      if l.strip()]
    example = {}
    for p in paths:
        text = run(*p, "--help").stdout
        line = text.split("\nExample:\n  ")[1].splitlines()[0] if "\nExample:\n  " in text else ""
        if "lspbd " + p[0] not in line:
            failures.append("lspbd %s --help has no example:\n%s" % (" ".join(p), text))
            continue
        example[" ".join(p)] = line.split("   (")[0]
    with open(os.path.join(tmp, "X.csv"), "w") as f:
        f.write("a,b\n0,0\n1,0\n0,1\n1,1\n0.5,0.5\n")
    with open(os.path.join(tmp, "Y.csv"), "w") as f:
        f.write("u\n0\n1\n1\n2\n1\n")
    with open(os.path.join(tmp, "states.csv"), "w") as f:
        f.write("x,y,d_x,d_y\n-100,40,1,0\n0,0,0,0\n")
    for name in ["train", "models", "reproduce", "predict", "lssvm fit", "lssvm predict", "generate-demos",
                 "completion"]:
        words = example[name].split()
        if name == "completion":
            words = ["lspbd", "completion", "bash"]  # the example sources it: run what it sources
        r = run(*words[1:], cwd=tmp)
        if r.returncode != 0:
            failures.append("the example of 'lspbd %s --help' fails: %s\n%s" % (name, example[name], r.stderr))
    for name, line in example.items():  # the files the others name exist (they run minutes: not run here)
        for w in line.split():
            if w.startswith("examples/") and not os.path.exists(os.path.join(tmp, w)):
                failures.append("the example of 'lspbd %s --help' names a missing %s" % (name, w))

    # bash completion: commands, a command's options, and files after an option.
    script = os.path.join(tmp, "lspbd.bash")
    with open(script, "w") as f:
        f.write(run("completion", "bash").stdout)

    def complete(*words):
        line = " ".join(words)
        code = ("source %s; COMP_WORDS=(%s); COMP_CWORD=%d; _lspbd; printf '%%s\\n' \"${COMPREPLY[@]}\"" %
                (script, line, len(words) - 1))
        return subprocess.run(["bash", "-c", code], capture_output=True, text=True, cwd=tmp).stdout.split()

    got = complete("lspbd", "tr")
    if got != ["train"]:
        failures.append("completion of 'lspbd tr': %s" % got)
    got = complete("lspbd", "train", "--de")
    if got != ["--demos"]:
        failures.append("completion of 'lspbd train --de': %s" % got)
    got = complete("lspbd", "lssvm", "")
    if sorted(got) != ["--help", "fit", "predict"]:
        failures.append("completion of 'lspbd lssvm ': %s" % got)
    got = complete("lspbd", "train", "--demos", "examples/demos_2")
    if got != ["examples/demos_2d.csv"]:
        failures.append("completion of a file after --demos: %s" % got)
finally:
    shutil.rmtree(tmp)

for f in failures:
    print("FAIL:", f)
print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
