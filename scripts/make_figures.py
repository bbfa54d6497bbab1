#!/usr/bin/env python3
"""Regenerates the figures of docs/validation.md from the programs that
measure them, drawn by `trimctl plot series` (gnuplot). Needs a build in
build/ with the benchmarks (cmake -DROTORTRIM_BENCH=ON; targets trimctl,
unsteady_bench, two_layer_bench) and gnuplot on PATH:

    scripts/make_figures.py

- docs/figures/ct_thrust.svg: Caradonna & Tung C_T against collective,
  measured, actuator BEMT (docs/validation.md §5) and the unsteady model
  (build/bin/unsteady_bench diag ct theta0=..., the defaults' result).
- docs/figures/policies_521.svg: layer-2 |r|/tol against layer-2
  evaluations for each Jacobian policy on cases/paper-5.21-two-layer.yaml
  (build/bin/two_layer_bench).
"""
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "bin")
FIG = os.path.join(ROOT, "docs", "figures")


def run(args):
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, check=True).stdout


def plot(spec, name):
    """Draws `spec` (trimctl plot series, README "Plots") as docs/figures/NAME.svg."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(spec, f, indent=1)
    try:
        subprocess.run([os.path.join(BIN, "trimctl"), "plot", "series", f.name, "-o",
                        os.path.join(FIG, name + ".svg")], check=True)
    finally:
        os.remove(f.name)


def ct_figure():
    collectives = [5, 8, 12]
    unsteady = []
    for t in collectives:
        out = run([os.path.join(BIN, "unsteady_bench"), "diag", "ct", "theta0=%g" % t])
        unsteady.append(float(re.search(r"result CFX \S+ CFY (\S+)", out).group(1)))
    plot({"title": "Caradonna & Tung hover, M_tip 0.439: thrust against collective",
          "panels": [{
              "xlabel": "collective theta0 (deg)", "ylabel": "C_T (-)",
              "series": [
                  {"title": "measured", "x": collectives, "y": [0.00213, 0.00459, 0.00796],
                   "draw": "points"},
                  {"title": "actuator BEMT", "x": collectives, "y": [0.00307, 0.00603, 0.01049]},
                  {"title": "unsteady free wake", "x": collectives, "y": unsteady},
              ]}]}, "ct_thrust")
    return unsteady


def policies_figure():
    series = []
    for policy in ["fd", "broyden", "lower-layer"]:
        out = run([os.path.join(BIN, "two_layer_bench"), "cases/paper-5.21-two-layer.yaml",
                   "--jacobian", policy, "--max-iterations", "15"])
        x, y, n = [], [], 0
        for m in re.finditer(r"layer 2 iter\s+\d+ \|r\|/tol\s+(\S+) evals (\d+)", out):
            n += int(m.group(2))
            x.append(n)
            y.append(float(m.group(1)))
        series.append({"title": policy, "x": x, "y": y})
    plot({"title": "paper 5.21, layer 2 (unsteady): convergence per Jacobian policy",
          "panels": [{
              "xlabel": "layer-2 evaluations (count)",
              "ylabel": "max |residual| / tolerance (-)", "log_y": True,
              "hline": 1, "hline_title": "tolerance", "series": series}]}, "policies_521")
    return series


if __name__ == "__main__":
    os.makedirs(FIG, exist_ok=True)
    print("unsteady C_T at 5, 8, 12 deg:", ct_figure())
    for s in policies_figure():
        print(s["title"], "evaluations", s["x"], "residual", s["y"])
    sys.exit(0)
