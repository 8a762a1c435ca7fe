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
def big_demos(rows):
    """One demonstration of `rows` samples of a 2-D spiral (t, x, y)."""
    def make():
        import math
        lines = ["demo,t,x,y"]
        for i in range(rows):
            a = 6 * math.pi * i / rows
            r = 100 * (1 - i / rows)
            lines.append("1,%.4f,%.6f,%.6f" % (0.01 * i, r * math.cos(a), r * math.sin(a)))
        return "\n".join(lines) + "\n"
    return make


CASES = [
    case("mat_whole_trains", 2, TRAIN, exit=0, files={"in.mat": seed("like.mat")}, present=["m.json"]),
    case("mat_truncated_half", 2, TRAIN, message="in.mat", files={"in.mat": seed("like.mat", 1500)}),
    case("mat_truncated_tail", 2, TRAIN, message="in.mat: not a complete .mat file: the element at byte 128 declares 2896 bytes",
         files={"in.mat": seed("like.mat", 3000)}),
    case("mat_truncated_last_byte", 2, TRAIN, message="but the file holds only 2895", files={"in.mat": seed("like.mat", 3031)}),
    # 50,000 rows: the exact fit's 50,000 x 50,000 matrix (18.6 GiB) is refused before it is allocated,
    # with what to do (a limit of 4 GiB set for the case, so that it does not depend on the machine's memory).
    case("train_50000_rows_exact", 3, ["train", "--demos", "big.csv", "--model-type", "ds1", "--sigma", "50", "--C",
                                       "100", "--training-rate", "0", "--no-preprocess", "-o", "m.json"],
         message="the exact fit of 49999 pairs needs", files={"big.csv": big_demos(50000)}, absent=["m.json"],
         env={"LSPBD_MEMORY_LIMIT_GIB": "4"}),
    case("read_dev_zero_as_csv", 3, ["train", "--demos", "/dev/zero", "-o", "m.json"],
         message="the limit of a file", absent=["m.json"], timeout=60),
    case("mat_huge_declared_field", 3, TRAIN, message="in.mat", files={"in.mat": seed("regress-oom-3730e5b62d53")}),
    case("task_goal_inside_obstacle", 10, ["experiment", "--task", "t.yaml", "--out", "out"],
         message="the goal (the task frame's origin) is inside obstacle 'cuboid'",
         files={"t.yaml": task_with("center: [0, -71.1, -419.7]", "center: [0, 0, 0]")}),
    case("task_start_inside_obstacle", 10, ["experiment", "--task", "t.yaml", "--out", "out"],
         message="is inside obstacle 'cylinder'",
         files={"t.yaml": task_with("center: [0, -400, -300]", "center: [0, -600, -300]")}),
]
