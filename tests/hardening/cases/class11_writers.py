# Class 11: a writer refuses what the matching reader would refuse (duplicate column names, values that are
# not finite), so no command writes a file lspbd itself cannot read. Round trips of extreme values and the
# writers' own refusals are in tests/io/test_io.cpp (MatrixCsv.ExtremeFiniteValuesRoundTripExactly,
# MatrixCsv.WriterRefusesWhatTheReaderRefuses, DemoCsv.WriterRefusesNamesTheReaderTakesForOtherColumns,
# ModelFile.WriterRefusesNonFiniteValues).

# A model whose names repeat (a hand-edited file): predict and reproduce would write a CSV with a column
# twice, which every CSV reader refuses; they refuse to write it, naming the file.
EDIT = """
import json, subprocess, sys
m = json.load(open("{fix}/m2.json"))
m["model"]["names"] = ["x", "x"]
json.dump(m, open("dup.json", "w"))
open("q.csv", "w").write("x,y\\n1,2\\n")
r = subprocess.run(["{cli}"] + %r, capture_output=True, text=True)
sys.stderr.write(r.stderr)
import os
os.remove("dup.json"); os.remove("q.csv")
sys.exit(r.returncode)
"""
CASES = [
    case("predict_duplicate_names", 11, python=EDIT % (["predict", "--model", "dup.json", "--x", "q.csv", "-o", "p.csv"],),
         message="p.csv: column name 'd_x' appears twice"),
    case("reproduce_duplicate_names", 11, python=EDIT % (["reproduce", "--model", "dup.json", "--start", "1,2", "-o", "t.csv"],),
         message="t.csv: column name 'x' appears twice"),
]
