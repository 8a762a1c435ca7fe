# Class 7: one strict number parser for every option, the task file, the CSV readers and the model file:
# finite decimal numbers only, integers never wrapped. A malformed option value is a usage error (exit 2,
# CLI11's convention for a value not of the option's type); a value of the right type out of range is 3.
import os

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
TRAIN = ["train", "--demos", "{ex}/demos_2d.csv", "-o", "m.json"]


def task_with(old, new):
    def make():
        text = open(os.path.join(SRC, "examples", "paper_task.yaml")).read()
        assert old in text, old
        return text.replace(old, new).replace("file: paper_demos.csv", "file: %s" %
                                              os.path.join(os.path.abspath(SRC), "examples", "paper_demos.csv"))
    return make


GEN = ["generate-demos", "--task", "t.yaml", "-o", "d.csv"]
CSV = ["lssvm", "fit", "--x", "x.csv", "--y", "y.csv", "--sigma", "1", "--C", "1", "-o", "m.json"]
Y = "u\n1\n2\n3\n"
CASES = [
    case("option_stride_wraps", 7, TRAIN + ["--stride", "4294967297"], exit=2,
         message="--stride: '4294967297' is not a whole number from -2147483648 to 2147483647"),
    case("option_stride_hex", 7, TRAIN + ["--stride", "0x10"], exit=2, message="'0x10' is not a whole number"),
    case("option_sigma_plus_minus", 7, TRAIN + ["--sigma", "+-1", "--C", "1"], exit=2,
         message="--sigma: '+-1' is not a number"),
    case("option_training_rate_nan", 7, TRAIN + ["--training-rate", "nan"], exit=2,
         message="--training-rate: 'nan' is not finite"),
    case("option_sigma_1e400", 7, TRAIN + ["--sigma", "1e400", "--C", "1"], exit=2, message="is out of range"),
    case("option_sigma_1e308", 7, TRAIN + ["--sigma", "1e308", "--C", "1"], exit=3,
         message="sigma and C must lie between 1e-150 and 1e150"),
    case("option_seed_negative", 7, ["generate-demos", "--task", "{fix}/paper_task.yaml", "--seed", "-1", "-o", "d.csv"],
         exit=2, message="--seed: '-1' is not a whole number from 0 to 4294967295"),
    case("option_approx_negative", 7, TRAIN + ["--approx", "nystrom:-5"],
         message="--approx: 'nystrom:-5' is not 'exact' or 'nystrom:M' with M a whole number from 1 to 10000000"),
    case("option_approx_wraps", 7, TRAIN + ["--approx", "nystrom:18446744073709551617"], message="--approx"),
    case("option_start_plus_minus", 7, ["reproduce", "--model", "{fix}/m2.json", "--start", "+-1,0", "-o", "t.csv"],
         message="--start: '+-1' is not a finite number"),
    case("option_start_inf", 7, ["reproduce", "--model", "{fix}/m2.json", "--start", "inf,0", "-o", "t.csv"],
         message="--start: 'inf' is not a finite number"),
    case("task_rate_plus_minus", 7, GEN, message="key 'demonstrations.generator.rate': '+-1' is not a number",
         files={"t.yaml": task_with("rate: 100", "rate: +-1")}),
    case("task_rate_hex", 7, GEN, message="'0x10' is not a number", files={"t.yaml": task_with("rate: 100", "rate: 0x10")}),
    case("task_rate_inf", 7, GEN, message="'.inf' is not finite", files={"t.yaml": task_with("rate: 100", "rate: .inf")}),
    case("task_seed_wraps", 7, GEN, message="seed': must be a whole number from 0 to 4294967295",
         files={"t.yaml": task_with("seed: 1\n", "seed: 4294967297\n")}),
    case("task_tremble_text", 7, GEN, message="tremble[0]': 'abc' is not a number",
         files={"t.yaml": task_with("tremble: [15, 8, 4]", "tremble: [abc, 8, 4]")}),
    case("csv_plus_minus", 7, CSV, message="x.csv line 3: column 'a' is not a number ('+-1')",
         files={"x.csv": "a\n1\n+-1\n3\n", "y.csv": Y}),
    case("csv_overflow", 7, CSV, message="x.csv line 2: column 'a' is out of range ('1e400')",
         files={"x.csv": "a\n1e400\n2\n3\n", "y.csv": Y}),
    case("csv_underflow_is_zero", 7, CSV, exit=0, files={"x.csv": "a\n1e-400\n2\n3\n", "y.csv": Y}, present=["m.json"]),
    case("csv_plus_one", 7, CSV, exit=0, files={"x.csv": "a\n+1\n2\n3\n", "y.csv": Y}, present=["m.json"]),
]


for v in ("4294967297", "-4294967295", "18446744073709551617", "1.0e0"):
    CASES.append(case("model_version_%s" % v, 7, ["predict", "--model", "m.json", "--x", "{ex}/demos_2d.csv", "-o", "p.csv"],
                      message="key 'version' is missing or not an integer",
                      files={"m.json": '{"format":"lspbd-motion-model","model":{},"version":%s}' % v}))
