"""`lspbd arm ik` and `lspbd simulate` end to end on the bundled paper task: a reproduced trajectory to
joints, an unperturbed simulated run, an intruder met with and without the force loop, a push, and bad
inputs (exit code 3 with a message that names the problem).

    test_cli_arm.py LSPBD_CLI EXAMPLES_DIR
"""
import json
import os
import sys
import tempfile

import numpy as np
from clilib import check, finish, runner, table

cli, examples = sys.argv[1], sys.argv[2]
task = os.path.join(examples, "paper_task.yaml")
run = runner(cli)


with tempfile.TemporaryDirectory() as tmp:
    model = os.path.join(tmp, "m.json")
    r = run("train", "--demos", os.path.join(examples, "paper_demos.csv"), "--model-type", "ds2", "--sigma", "300",
            "--C", "16", "--training-rate", "2", "--no-preprocess", "-o", model)
    check(r.returncode == 0, "train: %s" % r.stderr)

    # arm ik on a reproduced trajectory.
    traj = os.path.join(tmp, "traj.csv")
    r = run("reproduce", "--model", model, "--start", "0,-600,-520", "--dt", "0.05", "--velocity-field", "40", "-o", traj)
    check(r.returncode == 0, "reproduce: %s" % r.stderr)
    joints = os.path.join(tmp, "joints.csv")
    r = run("arm", "ik", "--traj", traj, "--task", task, "-o", joints)
    check(r.returncode == 0, "arm ik: %s" % r.stderr)
    j = table(joints)
    check(list(j)[:9] == ["start", "t", "q1", "q2", "q3", "q4", "q5", "q6", "q7"], "arm ik columns")
    check(np.all(j["reachable"] == 1), "every sample of the demo-start trajectory is reachable")
    check(np.all(j["position_error_mm"] < 1e-3), "IK position error < 1 um")
    check(np.all(j["limit_margin_deg"] > 0) and np.all(j["manipulability"] > 0), "inside the limits, not singular")
    check("reachable" in r.stdout and "manipulability" in r.stdout, "arm ik prints a summary")
    # The task has obstacles: every link is kept clear of them, the clearance is a column and a summary line.
    check(list(j)[-1] == "link_clearance_mm" and np.all(j["link_clearance_mm"] > 0), "arm ik: links clear")
    check("smallest clearance per link (mm): link_1" in r.stdout, "arm ik reports each link's clearance")
    r = run("arm", "ik", "--traj", traj, "--task", task, "-o", joints, "--no-avoid")
    check(r.returncode == 0 and "link_clearance_mm" not in list(table(joints)), "arm ik --no-avoid: %s" % r.stderr)

    # A sphere (r 30) crossing the path at 40 mm/s, on the arm: avoiding it, the tool (the model's 120 mm
    # cylinder, the task's tool) never touches it and the run converges; recomputed from sim.csv's measured
    # tool position against the ball where it is (centre + velocity * t, still before t = 0). Without
    # avoidance the ball hits the tool (a real threat).
    stable = os.path.join(tmp, "stable.json")
    r = run("train", "--demos", os.path.join(examples, "paper_demos.csv"), "--training-rate", "2", "-o", stable)
    check(r.returncode == 0, "train stable-ds1: %s" % r.stderr)
    centre, velocity = np.array([0, -206.6, -383.4]), np.array([0, -24.0, 32.0])
    for avoid in ("true", "false"):
        ball = os.path.join(tmp, "ball_%s.yaml" % avoid)
        with open(ball, "w") as f:
            f.write("\n".join([
                "frame: {position: [483, -446, 250], rpy: [0, -90, 146]}", "axes: [x, y, z]",
                "tool: {diameter: 120}", "limits: {speed: 50, acceleration: 20}",
                "boundary: {min: [-150, -700, -1100], max: [150, 150, 150]}",
                "obstacles: [{name: ball, type: sphere, center: [0, -206.6, -383.4], radius: 30, "
                "velocity: [0, -24, 32]}]",
                "starts: {list: [[0, -600, -300]]}", "model: {type: stable-ds1}",
                "demonstrations: {file: %s, training_rate: 2}" % os.path.join(examples, "paper_demos.csv"),
                "reproduction: {dt: 0.05, t_max: 120, max_speed: 50, velocity_field: {radius: 40}, "
                "avoid_obstacles: %s}" % avoid]) + "\n")
        out_b = os.path.join(tmp, "ball_out_%s" % avoid)
        r = run("simulate", "--task", ball, "--model", stable, "--out", out_b, "--start", "0,-600,-300",
                "--figures", "off")
        check(r.returncode == 0, "simulate with a crossing ball (avoid %s): %s" % (avoid, r.stderr))
        s = table(os.path.join(out_b, "sim.csv"))
        tool = np.column_stack([s["tool_x"], s["tool_y"], s["tool_z"]])
        at = centre + np.outer(np.maximum(s["t"], 0), velocity)
        clearance = np.min(np.linalg.norm(tool - at, axis=1) - 30 - 60)
        with open(os.path.join(out_b, "metrics.json")) as f:
            m = json.load(f)
        if avoid == "true":
            check(clearance >= 0, "avoiding, the tool stays clear of the crossing ball (%.1f mm)" % clearance)
            check(m["status"] == "converged" and m["reached_goal"], "avoiding, the arm still converges")
            check(m["peak_contact_force_n"] == 0, "avoiding, no contact (%s N)" % m["peak_contact_force_n"])
        else:
            check(clearance < 0 and m["peak_contact_force_n"] > 0,
                  "unguarded, the ball hits the tool (%.1f mm, %s N)" % (clearance, m["peak_contact_force_n"]))

    # An unperturbed run.
    out = os.path.join(tmp, "free")
    r = run("simulate", "--task", task, "--model", model, "--out", out, "--figures", "auto")
    check(r.returncode == 0, "simulate: %s" % r.stderr)
    m = json.load(open(os.path.join(out, "metrics.json")))
    check(m["reached_goal"] and m["final_error_mm"] <= 1.0 + 1e-9, "reaches the goal: %s" % m["status"])
    check(m["path_deviation_mm"] < 5.0, "follows the planned path within 5 mm: %g" % m["path_deviation_mm"])
    check(m["links_in_contact"] == [] and m["peak_contact_force_n"] == 0, "touches nothing")
    check(m["joint_limit_margin_deg"] > 0 and m["joint_speed_margin"] > 0, "within joint and speed limits")
    log = table(os.path.join(out, "sim.csv"))
    check({"t", "q1", "qd7", "ref_x", "tool_z", "f_x", "contact"} <= set(log), "sim.csv columns")
    # Figures need matplotlib and the build's Python package (not in the sanitizer build): the CLI says
    # which it did.
    if "figures skipped" in r.stdout:
        print("figures not checked:", r.stdout.split("figures skipped:")[1].strip())
    else:
        for f in ("tool_path.png", "joints.png", "force.png"):
            check(os.path.getsize(os.path.join(out, "figures", f)) > 5000, "figure " + f)

    # An intruder into the tool's path at t = 4 s: with the force loop the peak contact force is lower. On the
    # model's own motion (--no-avoid): the links' avoidance of the task's obstacles moves the arm in its null
    # space by amounts that change this 1-2 N comparison from build to build (the sanitizer's arithmetic).
    k = int(np.argmin(np.abs(log["t"] - 4.0)))
    to = np.array([log["tool_x"][k], log["tool_y"][k], log["tool_z"][k] - 60])
    frm = to + [0, 0, -250]
    spec = ",".join("%.6g" % v for v in [3, 1, *frm, *to, 40])
    out2 = os.path.join(tmp, "intruder")
    r = run("simulate", "--task", task, "--model", model, "--out", out2, "--intruder", spec, "--figures", "off",
            "--no-avoid")
    check(r.returncode == 0, "simulate with an intruder: %s" % r.stderr)
    m2 = json.load(open(os.path.join(out2, "metrics.json")))
    without = m2["without_force_loop"]
    check(without["peak_contact_force_n"] > 0, "the intruder hits the arm")
    check(m2["peak_contact_force_n"] < without["peak_contact_force_n"],
          "lower peak contact force with the force loop: %g vs %g" % (m2["peak_contact_force_n"], without["peak_contact_force_n"]))
    check(m2["reached_goal"], "still reaches the goal after the intruder")
    check(os.path.exists(os.path.join(out2, "sim_no_force_loop.csv")), "the run without the force loop is written")

    # A push on the tool: the wrist sensor sees it, the arm yields and still reaches the goal.
    out3 = os.path.join(tmp, "push")
    r = run("simulate", "--task", task, "--model", model, "--out", out3, "--push", "5,1,0,40,0", "--figures", "off")
    m3 = json.load(open(os.path.join(out3, "metrics.json")))
    check(r.returncode == 0 and m3["reached_goal"], "pushed run reaches the goal")
    check(abs(m3["peak_wrist_force_n"] - 40) < 10, "the wrist sensor measures the 40 N push: %g" % m3["peak_wrist_force_n"])

    check(m3["contacts"] and m3["contacts"][0]["reaction"] == "force loop" and m3["contacts"][0]["detection_delay_s"] < 0.02,
          "the push is detected within 20 ms and left to the force loop: %s" % m3["contacts"])
    check(m3["reached_goal"] == (m3["status"] == "converged" and m3["final_error_mm"] <= m3["tolerance_mm"]),
          "reached_goal agrees with the final error")
    # Where a motion carries on after a reaction: auto resolves to return for the paper's ds2 (no convergence
    # guarantee); --resume here overrides it, and the report says which was in force.
    check(m3["resume"] == "return", "auto resumes the paper's ds2 by going back: %s" % m3["resume"])
    out4 = os.path.join(tmp, "push-here")
    r = run("simulate", "--task", task, "--model", model, "--out", out4, "--push", "5,1,0,40,0", "--figures", "off",
            "--resume", "here", "--t-max", "1")
    check(r.returncode == 0 and json.load(open(os.path.join(out4, "metrics.json")))["resume"] == "here",
          "--resume here is in force: %s" % r.stderr)

    # Bad inputs: exit 3, a message naming the problem, nothing written.
    bad = os.path.join(tmp, "bad")
    r = run("simulate", "--task", task, "--model", model, "--out", bad, "--on-contact", "dodge")
    check(r.returncode == 3 and "'dodge' is not a contact reaction" in r.stderr and not os.path.exists(bad),
          "unknown --on-contact: %s" % r.stderr)
    r = run("simulate", "--task", task, "--model", model, "--out", bad, "--resume", "later")
    check(r.returncode == 3 and "'later' is not where a motion carries on after a contact" in r.stderr and
          not os.path.exists(bad), "unknown --resume: %s" % r.stderr)
    r = run("simulate", "--task", task, "--model", model, "--out", bad, "--start", "0,-600,2000")
    check(r.returncode == 3 and "out of the arm's reach" in r.stderr, "unreachable start: %s" % r.stderr)
    garbage = os.path.join(tmp, "arm.urdf")
    open(garbage, "w").write("<robot name='x'><link name='a'/><joint")
    r = run("simulate", "--task", task, "--model", model, "--out", bad, "--urdf", garbage)
    check(r.returncode == 3 and "not a valid URDF" in r.stderr, "wrong URDF: %s" % r.stderr)
    r = run("simulate", "--task", task, "--model", model, "--out", bad, "--mjcf", os.path.join(tmp, "none.xml"))
    check(r.returncode == 3 and "none.xml" in r.stderr, "missing MJCF: %s" % r.stderr)
    r = run("simulate", "--task", task, "--model", os.path.join(tmp, "none.json"), "--out", bad)
    check(r.returncode == 3 and "none.json" in r.stderr, "missing model: %s" % r.stderr)
    m2d = os.path.join(tmp, "m2d.json")
    run("train", "--demos", os.path.join(examples, "demos_2d.csv"), "--model-type", "ds1", "--sigma", "60", "--C", "100",
        "-o", m2d)
    r = run("simulate", "--task", task, "--model", m2d, "--out", bad)
    check(r.returncode == 3 and "dimensions" in r.stderr, "a 2-D model: %s" % r.stderr)
    r = run("arm", "ik", "--traj", os.path.join(tmp, "none.csv"), "--task", task, "-o", os.path.join(tmp, "j.csv"))
    check(r.returncode == 3, "arm ik with a missing trajectory: %s" % r.stderr)
    check(not os.path.exists(bad), "nothing written on error")

finish()
