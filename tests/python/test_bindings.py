"""The Python bindings against the C++ CLI on the same inputs, their errors, and their no-copy paths."""
import csv
import json
import pickle
import subprocess

import numpy as np
import pytest

import lspbd


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_train_and_reproduce_equal_the_cli_bit_for_bit(tmp_path, examples, cli):
    demos_file = examples / "demos_2d.csv"
    # The LS-SVM path alone: the CLI's preprocessing and training-rate rule off (lspbd.train has neither).
    subprocess.run([cli, "train", "--demos", str(demos_file), "--model-type", "ds2", "--sigma", "60", "--C", "1000",
                    "--no-preprocess", "--training-rate", "0", "-o", str(tmp_path / "m.json")], check=True,
                   capture_output=True)
    subprocess.run([cli, "reproduce", "--model", str(tmp_path / "m.json"), "--start", "-120,60", "--velocity-field",
                    "10", "-o", str(tmp_path / "traj.csv"), "--summary", str(tmp_path / "s.json")], check=True,
                   capture_output=True)
    header, table = read_csv(tmp_path / "traj.csv")
    model = lspbd.train(lspbd.read_demonstrations(str(demos_file)), type="ds2", sigma=60, C=1000)
    run = lspbd.reproduce(model, np.array([-120.0, 60.0]), lspbd.ReproductionOptions(velocity_field=10))
    assert header == ["start", "t", "x", "y", "d_x", "d_y", "dd_x", "dd_y"]
    # The CLI writes each double in its shortest round-trip form: the values compare exactly.
    np.testing.assert_array_equal(table[:, 1], run.trajectory.t)
    np.testing.assert_array_equal(table[:, 2:4], run.trajectory.x)
    np.testing.assert_array_equal(table[:, 4:6], run.trajectory.xdot)
    summary = json.load(open(tmp_path / "s.json"))[0]
    assert summary["status"] == str(run.status) == "converged"
    assert summary["final_error"] == run.final_error
    # The model file of the CLI evaluates like the model trained here.
    loaded = lspbd.load_motion_model(str(tmp_path / "m.json"))
    X = np.random.default_rng(0).normal(size=(20, 4)) * 50
    np.testing.assert_array_equal(loaded.evaluate_rows(X), model.evaluate_rows(X))


def test_lssvm_fit_predict_equal_the_cli(tmp_path, cli):
    rng = np.random.default_rng(1)
    X, Y = rng.normal(size=(30, 3)), rng.normal(size=(30, 2))
    lspbd.write_matrix_csv(str(tmp_path / "X.csv"), ["a", "b", "c"], X)
    lspbd.write_matrix_csv(str(tmp_path / "Y.csv"), ["u", "v"], Y)
    subprocess.run([cli, "lssvm", "fit", "--x", str(tmp_path / "X.csv"), "--y", str(tmp_path / "Y.csv"), "--sigma",
                    "1.5", "--C", "20", "-o", str(tmp_path / "m.json")], check=True, capture_output=True)
    subprocess.run([cli, "lssvm", "predict", "--model", str(tmp_path / "m.json"), "--x", str(tmp_path / "X.csv"),
                    "-o", str(tmp_path / "P.csv")], check=True, capture_output=True)
    _, P = read_csv(tmp_path / "P.csv")
    np.testing.assert_array_equal(P, lspbd.Lssvm.fit(X, Y, sigma=1.5, C=20).predict(X))


def test_lssvm_against_numpy_kkt_solve():
    rng = np.random.default_rng(2)
    X, y = rng.normal(size=(25, 2)), rng.normal(size=25)
    sigma, C = 0.8, 30.0
    K = np.exp(-((X[:, None, :] - X[None, :, :]) ** 2).sum(-1) / sigma**2)
    A = np.zeros((26, 26))
    A[0, 1:] = A[1:, 0] = 1
    A[1:, 1:] = K + np.eye(25) / C
    sol = np.linalg.solve(A, np.concatenate([[0.0], y]))
    m = lspbd.Lssvm.fit(X, y, sigma=sigma, C=C)
    np.testing.assert_allclose(m.bias[0], sol[0], atol=1e-10)
    np.testing.assert_allclose(m.alpha[:, 0], sol[1:], atol=1e-9)


def test_residuals_for_every_C_equal_numpy_refits():
    # Leave-one-block-out by brute force: refit the bordered KKT system without each block, in numpy.
    rng = np.random.default_rng(5)
    X, Y = rng.normal(size=(40, 2)), rng.normal(size=(40, 2))
    block = [i // 10 for i in range(40)]
    sigma, Cs = 0.9, [0.5, 20.0, 1e16]
    X[1] = X[0]  # a duplicate sample: K is singular, so C = 1e16 is refused
    residuals, errors = lspbd.block_residuals_for_each_C(X, Y, block, sigma, Cs)
    assert "numerically singular" in errors[2] and residuals[2] is None
    for C, R in zip(Cs[:2], residuals[:2]):
        expected = np.zeros_like(Y)
        for b in range(4):
            inside = np.array(block) != b
            Xi, Yi = X[inside], Y[inside]
            n = len(Xi)
            K = np.exp(-((Xi[:, None, :] - Xi[None, :, :]) ** 2).sum(-1) / sigma**2)
            A = np.zeros((n + 1, n + 1))
            A[0, 1:] = A[1:, 0] = 1
            A[1:, 1:] = K + np.eye(n) / C
            sol = np.linalg.solve(A, np.vstack([np.zeros((1, 2)), Yi]))
            Ko = np.exp(-((X[~inside][:, None, :] - Xi[None, :, :]) ** 2).sum(-1) / sigma**2)
            expected[~inside] = Y[~inside] - (Ko @ sol[1:] + sol[0])
        np.testing.assert_allclose(R, expected, atol=1e-8)


def test_fit_threads_can_be_limited_and_restored():
    initial = lspbd.fit_threads()
    lspbd.set_fit_threads(1)
    assert lspbd.fit_threads() == 1
    lspbd.set_fit_threads(0)
    assert lspbd.fit_threads() == initial


def test_errors_are_the_documented_exceptions_with_the_cpp_messages(tmp_path):
    with pytest.raises(lspbd.InputError, match="nope.csv: no such file"):
        lspbd.read_demonstrations(str(tmp_path / "nope.csv"))
    bad = tmp_path / "bad.csv"
    bad.write_text("demo,t,x\n0,0,1\n0,1,abc\n")
    with pytest.raises(lspbd.InputError, match="line 3: column 'x' is not a number"):
        lspbd.read_demonstrations(str(bad))
    with pytest.raises(lspbd.InvalidArgument, match="sigma must be a finite number > 0, got -1"):
        lspbd.Lssvm.fit(np.zeros((3, 1)), np.zeros(3), sigma=-1, C=1)
    with pytest.raises(lspbd.Error):  # the common base, itself a ValueError
        lspbd.model_type_from_string("ds3")
    assert issubclass(lspbd.Error, ValueError)
    with pytest.raises(TypeError):
        lspbd.Lssvm.fit("not an array", np.zeros(3), sigma=1, C=1)


def test_no_copy_paths_share_memory():
    rng = np.random.default_rng(3)
    m = lspbd.Lssvm.fit(rng.normal(size=(40, 3)), rng.normal(size=(40, 2)), sigma=1.0, C=10.0)
    # Views into the model, not copies: the same memory on every access, read-only.
    assert np.shares_memory(m.alpha, m.alpha)
    assert not m.alpha.flags.writeable
    # predict_into writes into the caller's array in place.
    out = np.zeros(2)
    address = out.__array_interface__["data"][0]
    m.predict_into(np.array([0.1, 0.2, 0.3]), out)
    assert out.__array_interface__["data"][0] == address
    np.testing.assert_array_equal(out, m.predict(np.array([[0.1, 0.2, 0.3]]))[0])
    with pytest.raises(TypeError):  # a float32 `out` cannot be written in place: rejected, not copied
        m.predict_into(np.array([0.1, 0.2, 0.3]), np.zeros(2, dtype=np.float32))
    # C and Fortran order, and integer input (converted), give the same predictions.
    Q = rng.normal(size=(5, 3))
    np.testing.assert_array_equal(m.predict(np.ascontiguousarray(Q)), m.predict(np.asfortranarray(Q)))
    np.testing.assert_array_equal(m.predict(np.ones((2, 3), dtype=np.int64)), m.predict(np.ones((2, 3))))


def test_models_pickle_through_their_json(examples):
    model = lspbd.train(lspbd.read_demonstrations(str(examples / "demos_3d.csv")), type="ds1", sigma=60, C=1000)
    back = pickle.loads(pickle.dumps(model))
    X = np.random.default_rng(4).normal(size=(10, 3)) * 40
    np.testing.assert_array_equal(back.evaluate_rows(X), model.evaluate_rows(X))
    reg = pickle.loads(pickle.dumps(model.regressor))
    np.testing.assert_array_equal(reg.predict(X), model.regressor.predict(X))


def test_motion_generator_streams_like_reproduce(examples):
    model = lspbd.train(lspbd.read_demonstrations(str(examples / "demos_2d.csv")), type="ds1", sigma=60, C=1000)
    opt = lspbd.ReproductionOptions(velocity_field=10)
    run = lspbd.reproduce(model, np.array([-100.0, 40.0]), opt)
    gen = lspbd.MotionGenerator(model, opt)
    gen.reset(np.array([-100.0, 40.0]))
    xs = [gen.position.copy()]
    while gen.step() == lspbd.Status.Running:
        xs.append(gen.position.copy())
    xs.append(gen.position.copy())
    np.testing.assert_array_equal(np.array(xs), run.trajectory.x)


def test_generator_cycle_interface_moves_goal_and_reports_clearance(examples):
    demos = lspbd.read_demonstrations(str(examples / "demos_3d.csv"))
    model = lspbd.train(demos, type="ds1", sigma=60, C=1000)
    gen = lspbd.MotionGenerator(model, lspbd.ReproductionOptions(velocity_field=10, t_max=60))
    start = np.array(demos.demos[0].x[0])
    gen.reset(start)
    out = gen.make_output()
    ball = lspbd.Obstacle("ball", lspbd.Sphere(center=model.goal + np.array([0.0, 0.0, 500.0]), radius=20.0))
    cycle = lspbd.GeneratorInput(obstacles=[ball])
    gen.step(cycle, out)
    assert out.clearance == pytest.approx(np.linalg.norm(out.position - ball.shape.center) - 20.0, abs=1e-9)
    assert out.nearest_obstacle == 0 and out.input_error == ""
    new_goal = model.goal + np.array([5.0, 5.0, 0.0])
    cycle.goal = new_goal
    while gen.step(cycle, out) == lspbd.Status.Running:
        pass
    assert out.status == lspbd.Status.Converged
    np.testing.assert_allclose(gen.goal, new_goal)
    assert np.linalg.norm(out.position - new_goal) < 1.0
    cycle.goal = np.array([np.nan, 0.0, 0.0])
    gen.step(cycle, out)
    assert "goal" in out.input_error
    with pytest.raises(ValueError, match=r"measured_position has shape \(1000000,\), expected \(3,\)"):
        gen.step(np.zeros(1000000))


def test_task_and_experiment(examples):
    task = lspbd.load_task(str(examples / "paper_task.yaml"))
    assert len(task.starts) == 50
    configs = [c for c in lspbd.paper_configs(task) if c.name in ("ds2", "ds2-no-vf")]
    out = lspbd.run_experiment(task, configs, draws=1)
    names = [c["name"] for c in out["results"]["configs"]]
    assert names == ["ds2", "ds2-no-vf"]
    by = {c["name"]: c for c in out["results"]["configs"]}
    assert by["ds2"]["con"]["median"] > by["ds2-no-vf"]["con"]["median"]
    assert "| ds2 |" in out["summary"]
    cyl = task.obstacles[0]
    assert lspbd.signed_distance(cyl, np.array([0.0, -400.0, -300.0])) == pytest.approx(-20.0)


def test_modulation_avoids_a_static_and_a_moving_obstacle(examples):
    demos = lspbd.read_demonstrations(str(examples / "demos_3d.csv"))
    model = lspbd.train(demos, type="ds1", sigma=60, C=1000)
    start = demos.demos[0].x[0]
    options = lspbd.ReproductionOptions(velocity_field=10, t_max=60)
    plain = lspbd.reproduce(model, start, options)
    # A ball on the unguarded path, half way along it. (A learned DS converges only near its demonstrations:
    # deflected too far, as by a ball placed a third of the way, this one diverges.)
    ball = lspbd.Obstacle("ball", lspbd.Sphere(center=plain.trajectory.x[len(plain.trajectory.x) // 2], radius=10.0))
    margin = 5.0
    # The M of the papers: the reference direction an eigenvector with 1 - 1/Gamma, at Gamma = 2 here.
    x = ball.shape.center + np.array([0.0, 0.0, 30.0])
    params = lspbd.ModulationParams(margin=margin)
    M = lspbd.modulation_matrix(x, ball, params, lspbd.reference_point(ball))
    assert lspbd.distance_gamma(ball, x, margin) == pytest.approx(2.0)
    np.testing.assert_allclose(M @ np.array([0.0, 0.0, 1.0]), [0.0, 0.0, 0.5], atol=1e-12)
    v, found = lspbd.modulate(x, np.array([0.0, 0.0, -10.0]), [ball], params)
    np.testing.assert_allclose(v, [0.0, 0.0, -5.0], atol=1e-12)
    assert found.nearest == 0 and found.gamma == pytest.approx(2.0) and not found.inside
    # reproduce() avoids the options' static obstacles; the unguarded motion passes through the ball.
    options.modulation = params
    options.obstacles = [ball]
    avoided = lspbd.reproduce(model, start, options)
    assert avoided.status == lspbd.Status.Converged
    dist = lambda r: min(lspbd.signed_distance(ball, p) for p in r.trajectory.x)  # noqa: E731
    assert dist(plain) < margin <= dist(avoided) + 1e-6
    # A goal inside the inflated obstacle is refused, naming it.
    options.goal = ball.shape.center
    with pytest.raises(lspbd.InvalidArgument, match="goal is inside obstacle 'ball'"):
        lspbd.reproduce(model, start, options)
    # The cycle interface: a moving obstacle (pose and velocity this cycle) that jumps onto the reference
    # is reported and left along its normal, never NaN.
    options.goal = None
    options.max_speed = 50.0
    gen = lspbd.MotionGenerator(model, options)
    gen.reset(start)
    out = gen.make_output()
    mover = lspbd.Obstacle("mover", lspbd.Sphere(center=start + np.array([0.0, -5.0, 0.0]), radius=10.0),
                           velocity=np.array([0.0, 200.0, 0.0]))
    np.testing.assert_allclose(mover.velocity, [0.0, 200.0, 0.0])
    gen.step(lspbd.GeneratorInput(obstacles=[mover]), out)
    assert out.inside_obstacle and gen.modulation.inside
    assert np.all(np.isfinite(out.position)) and np.linalg.norm(out.velocity) <= 50.0 + 1e-9


def test_model_kinds_learn_and_pickle(examples):
    import pickle

    import numpy as np

    kinds = lspbd.model_kinds()
    assert [k.name for k in kinds] == ["position", "ds1", "ds2", "prior-ds1", "stable-ds1", "gmr", "stable-ds2"]
    assert {k.name: k.stable for k in kinds}["stable-ds1"]
    assert {k.name: k.order for k in kinds}["ds2"] == "second order"
    demos = lspbd.read_demonstrations(str(examples / "demos_2d.csv"))
    for k in kinds:
        if k.learner == "lssvm":
            model = lspbd.learn(k.name, demos, sigma=60, C=1000, stride=4)
        else:
            model = lspbd.learn(k.name, demos, stride=4)
        again = pickle.loads(pickle.dumps(model))
        assert type(again) is type(model), k.name
        X = np.full((3, model.state_dim), 20.0)
        assert np.array_equal(model.evaluate_rows(X), again.evaluate_rows(X)), k.name
    with pytest.raises(lspbd.InvalidArgument, match="ds2 needs --sigma and --C"):
        lspbd.learn("ds2", demos)
    with pytest.raises(lspbd.InvalidArgument, match="stable-ds1"):
        lspbd.learn("ds9", demos)


@pytest.mark.skipif(not hasattr(lspbd, "arm_ik"), reason="built without the arm layer")
def test_arm_ik_equals_the_cli_and_keeps_the_links_clear(tmp_path, examples, cli):
    task_file = examples / "paper_task.yaml"
    model = tmp_path / "m.json"
    subprocess.run([cli, "train", "--demos", str(examples / "paper_demos.csv"), "--training-rate", "2", "-o",
                    str(model)], check=True, capture_output=True)
    subprocess.run([cli, "reproduce", "--model", str(model), "--task", str(task_file), "--start", "0,-600,-520",
                    "-o", str(tmp_path / "traj.csv")], check=True, capture_output=True)
    subprocess.run([cli, "arm", "ik", "--traj", str(tmp_path / "traj.csv"), "--task", str(task_file), "-o",
                    str(tmp_path / "j.csv")], check=True, capture_output=True)
    header, traj = read_csv(tmp_path / "traj.csv")
    jheader, joints = read_csv(tmp_path / "j.csv")
    task = lspbd.load_task(str(task_file))
    r = lspbd.arm_ik(task, traj[:, 2:5], t=traj[:, 1], start=traj[:, 0])
    np.testing.assert_array_equal(joints[:, 2:9], r.q)
    np.testing.assert_array_equal(joints[:, jheader.index("link_clearance_mm")], r.link_clearance)  # mm task
    assert all(r.reachable) and [name for name, _ in r.link_clearance_min][0] == "link_1"
    assert min(c for _, c in r.link_clearance_min) > 0
    off = lspbd.arm_ik(task, traj[:, 2:5], t=traj[:, 1], avoid_links=False)
    assert np.all(np.isinf(off.link_clearance))
    with pytest.raises(lspbd.InvalidArgument, match="more than ten times its reach"):
        lspbd.arm_ik(task, np.array([[1e9, 0.0, 0.0]]))


def test_depth_camera_and_obstacle_map_give_arrays_and_obstacles():
    cam = lspbd.DepthCamera()
    cam.position, cam.look_at, cam.noise = np.array([0.0, -1200, 600]), np.array([0.0, 0, 0]), 2.0
    ball = lspbd.Obstacle("ball", lspbd.Sphere(np.array([100.0, 0, 50]), 60.0))
    frame = lspbd.capture(cam, [ball], 0.0, 3)
    assert frame.depth.shape == (120, 160) and frame.points.shape[1] == 3 and len(frame.points) > 20
    # The returns lie on the ball, to the noise (2 mm along the ray).
    r = np.linalg.norm(frame.points - [100, 0, 50], axis=1)
    assert np.all(np.abs(r - 60) < 15)
    p = lspbd.ObstacleMapParams()
    p.voxel = 20.0
    m = lspbd.ObstacleMap(p)
    for k in range(10):
        m.update(lspbd.capture(cam, [ball], k / 30.0, k), cam)
    assert len(m.obstacles) == 1 and m.voxel_centres().shape[1] == 3


def test_unknown_obstacles_reach_the_reproduction_through_the_camera(examples):
    task = lspbd.load_task(str(examples / "paper_task.yaml"))
    assert task.obstacle_known == [True, True] and task.cameras == []
    task.obstacle_known = [False, False]
    assert lspbd.known_obstacles(task) == []
    cam = lspbd.DepthCamera()
    cam.position, cam.look_at, cam.up = np.array([1100.0, -350, -450]), np.array([0.0, -350, -450]), np.array([0.0, 0, 1])
    cam.noise, cam.dropout = 2.0, 0.02
    task.cameras = [cam]
    model = lspbd.train(lspbd.task_demonstrations(task), type="ds2", sigma=300, C=16)
    run = lspbd.reproduce_sensed(task, model, np.array([0.0, -600, -520]))
    assert str(run.status) == "converged"
    assert run.clearance - 60 >= 0  # against the true obstacles, the tool's radius off
