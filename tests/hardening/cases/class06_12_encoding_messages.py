# Class 6: text that is not UTF-8 (a CSV header, a task's names) is refused with exit 3 naming the file and
# line (it ended in exit 1 with a JSON library's type_error 316); a UTF-8 byte order mark is skipped.
# Class 12: a message never echoes more than about 80 characters of a field back.
import os

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")


def task(transform):
    def make():
        text = open(os.path.join(SRC, "examples", "paper_task.yaml")).read()
        text = text.replace("file: paper_demos.csv", "file: %s" %
                            os.path.join(os.path.abspath(SRC), "examples", "paper_demos.csv"))
        return transform(text)
    return make


def demos(header, bom=False):
    def make():
        rows = open(os.path.join(SRC, "examples", "demos_2d.csv"), "rb").read().split(b"\n", 1)[1]
        return (b"\xef\xbb\xbf" if bom else b"") + header + b"\n" + rows
    return make


TRAIN = ["train", "--demos", "d.csv", "--model-type", "ds1", "--sigma", "30", "--C", "100", "-o", "m.json"]
GEN = ["generate-demos", "--task", "t.yaml", "-o", "d.csv"]
CSV = ["lssvm", "fit", "--x", "x.csv", "--y", "y.csv", "--sigma", "1", "--C", "1", "-o", "m.json"]
HUGE = "9" * 10_000_000 + "x"
CASES = [
    case("csv_header_latin1", 6, TRAIN, message="d.csv line 1: header column 3 is not valid UTF-8 text ('x\\xe9')",
         files={"d.csv": demos(b"demo,t,x\xe9,y")}),
    case("csv_header_overlong_utf8", 6, TRAIN, message="is not valid UTF-8 text", files={"d.csv": demos(b"demo,t,\xc0\xafx,y")}),
    case("csv_header_utf8_ok", 6, TRAIN, exit=0, files={"d.csv": demos("demo,t,x\u00e9,y".encode())}, present=["m.json"]),
    case("csv_bom_skipped", 6, TRAIN, exit=0, files={"d.csv": demos(b"demo,t,x,y", bom=True)}, present=["m.json"]),
    case("task_name_latin1", 6, ["experiment", "--task", "t.yaml", "--out", "out"],
         message="t.yaml line 3, key 'name': is not valid UTF-8 text",
         files={"t.yaml": lambda: task(lambda t: t)().encode().replace(b"name: paper-obstacle-avoidance",
                                                                        b"name: caf\xe9")}),
    case("task_obstacle_name_latin1", 6, ["experiment", "--task", "t.yaml", "--out", "out"],
         message="key 'obstacles[0].name': is not valid UTF-8 text",
         files={"t.yaml": lambda: task(lambda t: t)().encode().replace(b"name: cylinder", b"name: cyl\xe9")}),
    case("csv_huge_field", 12, CSV, message="... (10000001 characters)", files={"x.csv": "a\n" + HUGE + "\n2\n", "y.csv": "u\n1\n2\n"}),
    case("csv_huge_header", 12, CSV, message="more than the limit of 256", files={"x.csv": "a" * 10_000_000 + "\n1\n2\n",
                                                                                 "y.csv": "u\n1\n2\n"}),
    case("option_huge_number", 12, TRAIN[:-2] + ["--stride", "9" * 100_000, "-o", "m.json"], exit=2, message="characters)",
         files={"d.csv": demos(b"demo,t,x,y")}),
    case("task_huge_key_refused", 12, GEN, message="not valid YAML", files={"t.yaml": task(lambda t: "k" * 10_000_000 + ": 1\n" + t)}),
    case("task_long_key", 12, GEN, message="(1000 characters)", files={"t.yaml": task(lambda t: "k" * 1000 + ": 1\n" + t)}),
    case("task_huge_name", 12, GEN, message="more than the limit of 256",
         files={"t.yaml": task(lambda t: t.replace("name: paper-obstacle-avoidance", "name: " + "n" * 10_000_000))}),
]
