#!/usr/bin/python3
"""Mirrors 03_paper_task.cpp: the paper's comparisons on its bundled replica, one demonstration draw."""
import sys

import lspbd

task = lspbd.load_task(sys.argv[1] if len(sys.argv) > 1 else "examples/paper_task.yaml")
configs = [c for c in lspbd.paper_configs(task) if c.name in ("position", "ds2", "ds2-no-vf")]
result = lspbd.run_experiment(task, configs, draws=1)["results"]
for c in result["configs"]:
    d = c["draws"][0]
    paper = c["paper"]
    con = f"{100 * paper['con']:.0f}%" if "con" in paper else "-"
    suc = f"{100 * paper['suc']:.0f}%" if "suc" in paper else "-"
    print(f"{c['name']:<10} con {100 * d['con']:3.0f}%  suc {100 * d['suc']:3.0f}%  (paper: con {con}, suc {suc})")
sys.exit(0 if result["configs"][1]["draws"][0]["con"] > result["configs"][2]["draws"][0]["con"] else 1)
