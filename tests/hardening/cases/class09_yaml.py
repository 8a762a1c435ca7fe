# Class 9: a key given twice is refused naming both lines (yaml-cpp keeps the last silently); a second
# YAML document is refused (it was ignored).
import os

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")


def task(transform):
    def make():
        text = open(os.path.join(SRC, "examples", "paper_task.yaml")).read()
        text = text.replace("file: paper_demos.csv", "file: %s" %
                            os.path.join(os.path.abspath(SRC), "examples", "paper_demos.csv"))
        return transform(text)
    return make


GEN = ["generate-demos", "--task", "t.yaml", "-o", "d.csv"]
CASES = [
    case("yaml_duplicate_top_key", 9, GEN, message="t.yaml line 2, key 'name': appears twice in one mapping (lines 1 and 2)",
         files={"t.yaml": task(lambda t: "name: a\nname: b\n" + t.replace("name: paper-obstacle-avoidance", ""))}),
    case("yaml_duplicate_nested_key", 9, GEN, message="key 'demonstrations.generator.seed': appears twice",
         files={"t.yaml": task(lambda t: t.replace("    seed: 1\n", "    seed: 1\n    seed: 2\n"))}),
    case("yaml_duplicate_flow_key", 9, GEN, message="key 'tool.diameter': appears twice",
         files={"t.yaml": task(lambda t: t.replace("tool: {diameter: 120}", "tool: {diameter: 120, diameter: 10}"))}),
    case("yaml_second_document", 9, GEN, message="a second YAML document ('---')",
         files={"t.yaml": task(lambda t: t + "---\nname: other\n")}),
    case("yaml_one_document_marker_ok", 9, GEN, exit=0, files={"t.yaml": task(lambda t: "---\n" + t)}, present=["d.csv"]),
]
