# Class 8: options that were ignored or accepted are checked: simulate --t-max 0, -1, nan; dt longer than
# t_max; an absurd push; and MuJoCo never writes its log into the working directory.
import os

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
SIM = ["simulate", "--task", "{fix}/paper_task.yaml", "--model", "{fix}/m3.json", "--figures", "off", "--out", "run"]


def task(transform):
    def make():
        text = open(os.path.join(SRC, "examples", "paper_task.yaml")).read()
        text = text.replace("file: paper_demos.csv", "file: %s" %
                            os.path.join(os.path.abspath(SRC), "examples", "paper_demos.csv"))
        return transform(text)
    return make


CASES = [
    case("simulate_t_max_zero", 8, SIM + ["--t-max", "0"], message="--t-max: 0.000000 s is not a duration from 0 to",
         robot=True),
    case("simulate_t_max_negative", 8, SIM + ["--t-max", "-1"], message="--t-max: -1.000000 s is not a duration",
         robot=True),
    case("simulate_t_max_nan", 8, SIM + ["--t-max", "nan"], exit=2, message="--t-max: 'nan' is not finite", robot=True),
    case("simulate_t_max_huge", 8, SIM + ["--t-max", "1e9"], message="is not a duration from 0 to 3600", robot=True),
    case("simulate_push_1e308", 8, SIM + ["--t-max", "1", "--push", "0.1,0.1,1e308,0,0"],
         message="more than the limit of 10000", robot=True, absent=["MUJOCO_LOG.TXT"]),
    case("simulate_push_negative_start", 8, SIM + ["--t-max", "1", "--push", "-1,0.1,10,0,0"], message="--push needs",
         robot=True),
    # The largest allowed push makes the simulation unstable: MuJoCo's warnings go into metrics.json, never a
    # MUJOCO_LOG.TXT in the working directory.
    case("simulate_push_limit_no_log_file", 8, SIM + ["--t-max", "1", "--push", "0.35,0.3,10000,0,0"], exit=0,
         robot=True, absent=["MUJOCO_LOG.TXT"], present=["run/metrics.json"], timeout=300),
    case("reproduce_dt_over_t_max", 8, ["reproduce", "--model", "{fix}/m2.json", "--start", "-100,40", "--dt", "10",
                                        "--t-max", "1", "-o", "t.csv"], message="dt (10 s) is longer than t_max (1 s)"),
    case("task_dt_over_t_max", 8, ["generate-demos", "--task", "t.yaml", "-o", "d.csv"],
         message="key 'reproduction.dt': is longer than reproduction.t_max (5 > 1 s)",
         files={"t.yaml": task(lambda t: t.replace("  dt: 0.05 ", "  dt: 5 ").replace("  t_max: 120", "  t_max: 1"))}),
]
