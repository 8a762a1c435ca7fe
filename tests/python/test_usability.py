"""Issue 20 part 3: readable reprs, short type errors, MotionGenerator.set_goal / set_obstacles between steps."""
import numpy as np
import pytest

import lspbd


@pytest.fixture
def ds1(examples):
    return lspbd.train(lspbd.read_demonstrations(str(examples / "demos_2d.csv")), type="ds1", sigma=60, C=1000)


def test_reprs_show_the_values(examples, ds1):
    assert repr(lspbd.LssvmParams(sigma=2.0, C=5.0)) == "LssvmParams(sigma=2.0, C=5.0)"
    text = repr(ds1)
    assert text.startswith("LssvmMotionModel(type=ModelType.FirstOrderDs, dim=2,")
    assert "goal=[0., 0.]" in text and "support=<array 600x2>" in text and "sigma=60.0, C=1000.0" in text
    run = lspbd.reproduce(ds1, np.array([-120.0, 60.0]), lspbd.ReproductionOptions(tol=1.0))
    text = repr(run)
    assert "status=converged" in text and "final_error=%r" % round(run.final_error, 6) in text
    assert "x=<array %dx2>" % len(run.trajectory.t) in text
    assert repr(lspbd.ReproductionOptions(velocity_field=10)).startswith("ReproductionOptions(velocity_field="
                                                                          "VelocityFieldParams(radius=10.0")
    demos = lspbd.read_demonstrations(str(examples / "demos_2d.csv"))
    assert repr(demos.demos[0]).startswith("Demonstration(id=1, t=<array 201>, x=<array 201x2>")
    for cls in [c for c in vars(lspbd._lspbd).values() if isinstance(c, type) and not issubclass(c, BaseException)]:
        assert "__repr__" in vars(cls) or hasattr(cls, "__members__"), cls  # every class has a readable repr


def test_type_errors_name_the_argument_and_the_expectation(ds1):
    with pytest.raises(TypeError) as e:
        lspbd.train("examples/demos_2d.csv", type="ds1", sigma=60, C=1000)
    text = str(e.value)
    assert text.splitlines()[0] == "train(): argument 'demos' must be Demonstrations, got str"
    assert "Invoked with" not in text and "lspbd._lspbd." not in text and len(text.splitlines()) == 4
    with pytest.raises(TypeError, match=r"^reproduce\(\): argument 'start' must be array\[m floats\], got str"):
        lspbd.reproduce(ds1, "start")
    with pytest.raises(TypeError, match=r"^ReproductionOptions\(\): argument 'dt' must be Optional\[float\], got str"):
        lspbd.ReproductionOptions(dt="fast")
    with pytest.raises(TypeError, match=r"^reset\(\): argument 'start' must be array\[m floats\], got dict"):
        lspbd.MotionGenerator(ds1).reset({})
    with pytest.raises(TypeError, match=r"^fit\(\): argument 'sigma' must be float, got NoneType"):
        lspbd.Lssvm.fit(np.zeros((3, 1)), np.zeros(3), sigma=None, C=1.0)
    options = lspbd.ReproductionOptions()
    with pytest.raises(TypeError, match=r"^ReproductionOptions\.tol must be Optional\[float\], got str$"):
        options.tol = "tight"
    options.tol = 2  # an int converts, as before
    assert options.tol == 2.0
    # Errors that are not pybind11's overload mismatch pass through unchanged.
    with pytest.raises(lspbd.InvalidArgument):
        lspbd.Lssvm.fit(np.zeros((3, 1)), np.zeros(3), sigma=-1.0, C=1.0)


def test_set_goal_between_steps_equals_the_cycle_input(ds1):
    start, goal = np.array([-100.0, 40.0]), np.array([20.0, -10.0])
    opt = lspbd.ReproductionOptions(velocity_field=10)
    a, b = lspbd.MotionGenerator(ds1, opt), lspbd.MotionGenerator(ds1, opt)
    a.reset(start)
    b.reset(start)
    out = b.make_output()
    for _ in range(30):
        a.step()
        b.step(lspbd.GeneratorInput(), out)
    a.set_goal(goal)  # between steps ...
    b.step(lspbd.GeneratorInput(goal=goal), out)  # ... is what a cycle's goal does
    a.step()
    np.testing.assert_array_equal(a.position, b.position)
    while a.step() == lspbd.Status.Running:
        pass
    assert a.status == lspbd.Status.Converged and np.linalg.norm(a.position - goal) < 1.0
    np.testing.assert_array_equal(a.goal, goal)
    with pytest.raises(lspbd.InvalidArgument, match="set_goal: goal: a NaN or infinite entry; kept the previous goal"):
        a.set_goal(np.array([np.nan, 0.0]))
    with pytest.raises(lspbd.InvalidArgument, match="not one entry per dimension"):
        a.set_goal(np.zeros(3))
    np.testing.assert_array_equal(a.goal, goal)


def test_set_obstacles_between_steps_are_avoided(examples):
    demos = lspbd.read_demonstrations(str(examples / "demos_3d.csv"))
    model = lspbd.train(demos, type="ds1", sigma=60, C=1000)
    start = np.array(demos.demos[0].x[0])
    opt = lspbd.ReproductionOptions(velocity_field=10, t_max=60)
    opt.modulation = lspbd.ModulationParams(enabled=True)
    free = lspbd.reproduce(model, start, opt)
    # A ball on the free path's middle, put there after the motion started.
    middle = free.trajectory.x[len(free.trajectory.t) // 2]
    ball = lspbd.Obstacle("ball", lspbd.Sphere(center=middle, radius=10.0))
    gen = lspbd.MotionGenerator(model, opt)
    gen.reset(start)
    gen.step()
    gen.set_obstacles([ball])
    closest = np.inf
    while gen.step() == lspbd.Status.Running:
        closest = min(closest, lspbd.signed_distance(ball, gen.position))
    assert gen.status == lspbd.Status.Converged
    assert closest > 0  # never inside the ball the free path went through
    free_closest = min(lspbd.signed_distance(ball, x) for x in free.trajectory.x)
    assert free_closest < 0


def test_type_stubs_cover_the_module():
    import ast
    import pathlib
    stub = pathlib.Path(lspbd.__file__).parent / "_lspbd.pyi"
    tree = ast.parse(stub.read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in vars(lspbd._lspbd) if not n.startswith("_")}
    assert public <= stubbed, sorted(public - stubbed)
    gen = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "MotionGenerator")
    assert {"set_goal", "set_obstacles", "step", "reset"} <= {f.name for f in gen.body if isinstance(f, ast.FunctionDef)}


@pytest.mark.parametrize("kind", ["ds1", "ds2", "position"])
@pytest.mark.parametrize("s", [0.5, 2.0, 5.0])
def test_time_scale_at_the_default_dt_is_the_same_path_in_1_over_s_of_the_time(examples, kind, s):
    # x_s(t) = x_1(s t): with dt left to its default the reproduction takes the same steps (dt / s each).
    model = lspbd.train(lspbd.read_demonstrations(str(examples / "demos_2d.csv")), type=kind, sigma=60, C=1000)
    start = np.array([-100.0, 40.0])
    if kind == "position":
        with pytest.raises(ValueError, match=r"time scale %g: a position-recursion model \(eq. 1\) steps by its "
                                             r"training sampling period .* speed cannot be scaled" % s):
            lspbd.reproduce(model, start, lspbd.ReproductionOptions(time_scale=s))
        return
    base = lspbd.reproduce(model, start, lspbd.ReproductionOptions(velocity_field=10))
    fast = lspbd.reproduce(model, start, lspbd.ReproductionOptions(velocity_field=10, time_scale=s))
    assert base.status == fast.status == lspbd.Status.Converged
    np.testing.assert_allclose(fast.trajectory.t, base.trajectory.t / s, rtol=1e-12)
    np.testing.assert_allclose(fast.trajectory.x, base.trajectory.x, rtol=0, atol=1e-9 * np.abs(base.trajectory.x).max())
    np.testing.assert_allclose(fast.trajectory.xdot, s * base.trajectory.xdot, rtol=0,
                               atol=1e-9 * s * np.abs(base.trajectory.xdot).max())
    # The generator stepped by hand: the same.
    g = lspbd.MotionGenerator(model, lspbd.ReproductionOptions(velocity_field=10, time_scale=s))
    g.reset(start)
    while g.status == lspbd.Status.Running:
        g.step()
    assert g.steps == len(base.trajectory.t) - 1
    assert g.time == pytest.approx(base.trajectory.t[-1] / s, rel=1e-12)
    np.testing.assert_allclose(g.position, base.trajectory.x[-1], rtol=0, atol=1e-9 * np.abs(base.trajectory.x).max())
