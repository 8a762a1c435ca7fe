# Classes 2 (truncated binary input), 3 (memory from small inputs) and 10 (task geometry): these held
# when the corpus was made; the cases keep them holding.
import os

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
SEEDS = os.path.join(SRC, "fuzz", "seeds", "fuzz_lasa_mat")


def seed(name, cut=None):
    def make():
        data = open(os.path.join(SEEDS, name), "rb").read()
        return data[:cut] if cut else data
    return make


def task_with(old, new):
    def make():
        text = open(os.path.join(SRC, "examples", "paper_task.yaml")).read()
        assert old in text, old
        return text.replace(old, new).replace("file: paper_demos.csv", "file: %s" %
                                              os.path.join(os.path.abspath(SRC), "examples", "paper_demos.csv"))
    return make


TRAIN = ["train", "--demos", "in.mat", "--model-type", "ds1", "--sigma", "1", "--C", "1", "-o", "m.json"]
CASES = [
    case("mat_whole_trains", 2, TRAIN, exit=0, files={"in.mat": seed("like.mat")}, present=["m.json"]),
    case("mat_truncated_half", 2, TRAIN, message="in.mat", files={"in.mat": seed("like.mat", 1500)}),
    case("mat_truncated_tail", 2, TRAIN, message="in.mat: not a complete .mat file: the element at byte 128 declares 2896 bytes",
         files={"in.mat": seed("like.mat", 3000)}),
    case("mat_truncated_last_byte", 2, TRAIN, message="but the file holds only 2895", files={"in.mat": seed("like.mat", 3031)}),
    case("mat_huge_declared_field", 3, TRAIN, message="in.mat", files={"in.mat": seed("regress-oom-3730e5b62d53")}),
    case("task_goal_inside_obstacle", 10, ["experiment", "--task", "t.yaml", "--out", "out"],
         message="the goal (the task frame's origin) is inside obstacle 'cuboid'",
         files={"t.yaml": task_with("center: [0, -71.1, -419.7]", "center: [0, 0, 0]")}),
    case("task_start_inside_obstacle", 10, ["experiment", "--task", "t.yaml", "--out", "out"],
         message="is inside obstacle 'cylinder'",
         files={"t.yaml": task_with("center: [0, -400, -300]", "center: [0, -600, -300]")}),
]
