# Class 1: inputs that crashed (SIGSEGV, stack overflow) must be refused with exit 3 and a message.
import os
import re

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")


def iiwa():
    return open(os.path.join(SRC, "models", "iiwa14.urdf")).read()


def first_joint_origin(xyz):
    def make():
        return re.sub(r'(<joint name="[^"]*" type="revolute">\s*<parent link="[^"]*"/>\s*<child link="[^"]*"/>\s*'
                      r'<origin xyz=")[^"]*', r"\g<1>" + xyz, iiwa(), count=1)
    return make


def axis(xyz):
    return lambda: iiwa().replace('<axis xyz="0 1 0"/>', '<axis xyz="%s"/>' % xyz, 1)


def fixed_chain(n):
    def make():
        links = "".join('<link name="l%d"/>' % i for i in range(n + 1))
        joints = "".join('<joint name="j%d" type="fixed"><parent link="l%d"/><child link="l%d"/></joint>' % (i, i, i + 1)
                         for i in range(n))
        return '<robot name="r">' + links + joints + "</robot>"
    return make


def nested(depth):
    return lambda: '<robot name="r">' + "<a>" * depth + "</a>" * depth + "</robot>"


IK = ["arm", "ik", "--traj", "{fix}/traj.csv", "--task", "{fix}/paper_task.yaml", "--urdf", "a.urdf", "-o", "j.csv"]


def ik(name, urdf, message):
    return case(name, 1, IK, message=message, files={"a.urdf": urdf}, robot=True)


CASES = [
    case("urdf_bundled_works", 1, IK, exit=0, files={"a.urdf": iiwa}, robot=True, present=["j.csv"]),
    ik("urdf_axis_zero", axis("0 0 0"), "joint 'joint_a2': its axis is zero"),
    ik("urdf_axis_tiny", axis("1e-300 0 0"), "joint 'joint_a2': its axis is zero"),
    ik("urdf_axis_without_xyz", lambda: iiwa().replace('<axis xyz="0 1 0"/>', '<axis/>', 1),
       "joint 'joint_a2': its <axis> has no xyz"),
    ik("urdf_axis_huge", axis("1e308 1e308 0"), "joint 'joint_a2'"),
    ik("urdf_origin_1e308", first_joint_origin("1e308 0 0"), "joint 'joint_a1': origin xyz"),
    ik("urdf_origin_inf", first_joint_origin("inf 0 0"), "a.urdf"),
    ik("urdf_origin_nan", first_joint_origin("nan 0 0"), "a.urdf"),
    ik("urdf_rpy_1e308", lambda: iiwa().replace('<origin xyz="0 0 0.1575" rpy="0 0 0"/>',
                                                '<origin xyz="0 0 0.1575" rpy="1e308 0 0"/>', 1), "joint 'joint_a1': origin rpy"),
    ik("urdf_100000_fixed_joints", fixed_chain(100000), "more than the limit of 1000 joints"),
    ik("urdf_nested_200000", nested(200000), "nested more than"),
    ik("urdf_nested_10000", nested(10000), "nested more than"),
]

# Python: an array of the wrong length is a ValueError naming the expected shape, never a crash or a silent
# change of dimension.
PY_GEN = """
import numpy as np, lspbd
m = lspbd.load_motion_model(%r)
g = lspbd.MotionGenerator(m)
g.reset(np.zeros(2))
try:
    g.step(np.zeros(%d))
except ValueError as e:
    print(e)
    raise SystemExit(3)
"""


for n in (3, 1, 1000000):
    CASES.append(case("python_step_length_%d" % n, 1, python="", exit=3, message="expected (2,)"))
    CASES[-1]["python"] = PY_GEN % ("{fix}/m2.json", n)
CASES.append(case("python_reset_length", 1, exit=3, message="start has 1000000 entries, the model has 2", python="""
import numpy as np, lspbd
g = lspbd.MotionGenerator(lspbd.load_motion_model("{fix}/m2.json"))
try:
    g.reset(np.zeros(1000000))
except ValueError as e:
    print(e)
    raise SystemExit(3)
"""))
CASES.append(case("python_demonstration_shape", 1, exit=3, message="expected (5, d)", python="""
import numpy as np, lspbd
try:
    lspbd.Demonstration(np.arange(5.0), np.zeros((7, 2)), 1)
except ValueError as e:
    print(e)
    raise SystemExit(3)
"""))
