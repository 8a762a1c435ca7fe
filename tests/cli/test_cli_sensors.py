"""`lspbd reproduce --task` with obstacles only a depth camera sees (examples/paper_task_seen.yaml): from starts
along the paper's line every run converges and the summary, measured against the true obstacles, reports no
collision; `--view` writes the camera's perception into the page; a camera beyond a real one's rate is refused
with exit 3, naming the key."""
import json
import os
import subprocess
import sys
import tempfile

cli, examples = sys.argv[1], sys.argv[2]
failures = 0


def check(ok, what):
    global failures
    if not ok:
        failures += 1
        print("FAIL:", what)


def run(*args, cwd=None):
    return subprocess.run([cli, *args], capture_output=True, text=True, cwd=cwd)


with tempfile.TemporaryDirectory() as tmp:
    model = os.path.join(tmp, "m.json")
    r = run("train", "--demos", os.path.join(examples, "paper_demos.csv"), "--columns", "x,y,z", "-o", model)
    check(r.returncode == 0, "train: %s" % r.stderr)
    seen = os.path.join(examples, "paper_task_seen.yaml")
    for start in ("0,-600,-1000", "0,-600,-520", "0,-600,-300"):
        summary = os.path.join(tmp, "s.json")
        r = run("reproduce", "--model", model, "--task", seen, "--start", start, "-o", os.path.join(tmp, "r.csv"),
                "--summary", summary)
        check(r.returncode == 0, "reproduce from %s: %s" % (start, r.stderr))
        if r.returncode == 0:
            s = json.load(open(summary))[0]
            check(s["status"] == "converged", "converged from %s: %s" % (start, s["status"]))
            check(s["collided"] is False and s["min_clearance"] > 0, "clear of the true obstacles from %s" % start)
    # The page of a sensed run draws what the camera saw: the perception block, its frames and voxels.
    page = os.path.join(tmp, "view.html")
    r = run("reproduce", "--model", model, "--task", seen, "--start", "0,-600,-300", "-o", os.path.join(tmp, "v.csv"),
            "--view", page)
    check(r.returncode == 0, "reproduce --view: %s" % r.stderr)
    if r.returncode == 0:
        html = open(page).read()
        check('"perception"' in html and '"voxels"' in html and '"known":false' in html,
              "the page holds the perception and the unknown obstacles")
    bad = os.path.join(tmp, "bad.yaml")
    text = open(seen).read().replace("resolution: [160, 120]}", "resolution: [160, 120], rate: 1000}")
    with open(bad, "w") as f:
        f.write(text)
    os.symlink(os.path.join(examples, "paper_demos.csv"), os.path.join(tmp, "paper_demos.csv"))
    r = run("reproduce", "--model", model, "--task", bad, "--start", "0,-600,-300", "-o", os.path.join(tmp, "b.csv"))
    check(r.returncode == 3 and "sensors[0].rate" in r.stderr, "a 1000 Hz camera refused: %s" % r.stderr)
    check(not os.path.exists(os.path.join(tmp, "b.csv")), "nothing written for a refused task")

print("cli_sensors: %s" % ("ok" if failures == 0 else "%d failures" % failures))
sys.exit(1 if failures else 0)
