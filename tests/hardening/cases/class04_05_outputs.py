# Classes 4 and 5: outputs are staged and renamed into place only when the whole command succeeded; -o and
# --summary on one path are refused; an existing non-folder where a folder is expected, and a device node
# or a folder where a file is expected, are refused with exit 3 (lspbd writes by renaming a finished file
# into place, which would replace a device node: docs/errors.md says so).
import os

REP = ["reproduce", "--model", "{fix}/m2.json", "--start", "-100,40"]
SIM = ["simulate", "--task", "{fix}/paper_task.yaml", "--model", "{fix}/m3.json", "--t-max", "1", "--figures", "off"]
EXP = ["experiment", "--task", "{fix}/paper_task.yaml", "--draws", "1", "--configs", "ds2"]


def unchanged(name, text):
    def check(d):
        with open(os.path.join(d, name)) as f:
            return "" if f.read() == text else "%s was changed" % name
    return check


CASES = [
    case("reproduce_summary_missing_folder", 4, REP + ["-o", "t.csv", "--summary", "no/such/s.json"],
         message="no/such/s.json: the folder 'no/such' does not exist"),
    case("reproduce_output_missing_folder", 4, REP + ["-o", "no/t.csv", "--summary", "s.json"],
         message="no/t.csv: the folder 'no' does not exist"),
    case("reproduce_same_path", 5, REP + ["-o", "t.csv", "--summary", "./t.csv"],
         message="./t.csv: named for two outputs of this command", files={"t.csv": "old\n"}),
    case("reproduce_output_is_folder", 5, REP + ["-o", "adir"], message="adir: is a folder; name a file to write",
         files={"adir/keep": "x"}),
    # A FIFO stands for a device node (/dev/null itself would be replaced, as root, by a binary that failed this).
    case("reproduce_output_fifo", 5, REP + ["-o", "fifo"], message="fifo: is not a regular file",
         setup=lambda d: os.mkfifo(os.path.join(d, "fifo")), check=lambda d: "" if __import__("stat").S_ISFIFO(
             os.stat(os.path.join(d, "fifo")).st_mode) else "the FIFO was replaced"),
    case("reproduce_same_path_absent", 5, REP + ["-o", "n.csv", "--summary", "./n.csv"],
         message="./n.csv: named for two outputs of this command"),
    case("reproduce_ok_both", 4, REP + ["-o", "t.csv", "--summary", "s.json"], exit=0, present=["t.csv", "s.json"]),
    case("reproduce_keeps_old_on_error", 4, REP + ["-o", "t.csv", "--summary", "no/s.json"], message="no/s.json",
         files={"t.csv": "old\n"}, check=unchanged("t.csv", "old\n")),
    case("experiment_out_is_file", 5, EXP + ["--out", "f"], message="f: exists and is not a folder", files={"f": "x"}),
    case("experiment_bad_config_no_folder", 4, EXP[:-1] + ["nosuch", "--out", "out"],
         message="--configs: 'nosuch' is not a configuration"),
    case("simulate_out_is_file", 5, SIM + ["--out", "f"], message="f: exists and is not a folder", files={"f": "x"},
         robot=True),
    case("simulate_out_under_file", 5, SIM + ["--out", "f/run"], message="'f' is not a folder", files={"f": "x"},
         robot=True),
    case("lasa_out_is_file", 5, ["lasa", "--data", "nosuch", "--out", "f"], message="f: exists and is not a folder",
         files={"f": "x"}),
    case("tune_out_is_file", 5, ["tune", "--task", "{fix}/paper_task.yaml", "--sigmas", "300", "--Cs", "16", "--out", "f"],
         message="f: exists and is not a folder", files={"f": "x"}),
]
