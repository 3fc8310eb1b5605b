"""The README's kernel table from a pytest-benchmark JSON file: each compiled solver's median
time per cell-step (per pair-step for the SPH kernels too), its IQR, and its ratio to the vector
yardstick (``vector_baseline.vector_steps``) at the same n, both as benchmarked in the same run and
as timed just before the solver's benchmark (the one to trust on a drifting VM):

    python -m pytest tests/benchmarks/test_speed.py -k "compiled_steps or baseline_steps" \\
        --benchmark-enable --benchmark-json=bench.json
    python tests/benchmarks/ratio_table.py bench.json
"""

from __future__ import annotations

import json
import sys

import pandas as pd


def ratio_table(report):
    rows, yardstick = [], {}
    for bench in report["benchmarks"]:
        info, stats = bench["extra_info"], bench["stats"]
        name = bench["name"]
        if "steps" not in info:  # a 2D benchmark (table_2d)
            continue
        cell_steps = info["n"] * info["steps"]
        if name.startswith("test_first_order_baseline_steps[vector"):
            yardstick[info["n"]] = stats["median"] / cell_steps
        if not name.startswith("test_compiled_steps"):
            continue
        solver = bench["params"]["name"] + (f" (h = {info['h_over_dx']} dx)" if "h_over_dx" in info else "")
        pairs = info.get("pairs") or 0
        rows.append({
            "solver": solver, "n": info["n"], "integrator": info["integrator"],
            "ns per cell-step": 1e9 * stats["median"] / cell_steps,
            "IQR (ns)": 1e9 * stats["iqr"] / cell_steps,
            "ns per pair-step": 1e9 * stats["median"] / (pairs * info["steps"]) if pairs else float("nan"),
            "rounds": stats["rounds"],
            "yardstick ns beside it": info.get("yardstick_ns", float("nan")),
        })
    table = pd.DataFrame(rows)
    table["ratio to yardstick"] = [row["ns per cell-step"] / (1e9 * yardstick[row["n"]]) if row["n"] in yardstick
                                   else float("nan") for _, row in table.iterrows()]
    # the ratio to the yardstick timed just before each benchmark (test_speed._yardstick_ns): the
    # VM's speed drifts within a run, so this is the ratio to trust
    table["ratio to yardstick beside it"] = [row["ns per cell-step"] / row["yardstick ns beside it"]
                                             for _, row in table.iterrows()]
    yard = pd.DataFrame({"n": list(yardstick), "yardstick ns per cell-step": [1e9 * v for v in yardstick.values()]})
    return table, yard


def table_2d(report):
    """The 2D benchmarks (``test_speed_2d.py``): M cell-updates/s and M pair evaluations/s per
    core, ns per cell-update, and where the same file holds the 1D compiled loop's benchmarks,
    the ratio of the 2D operator's cost per cell to the 1D step's at the largest 1D n."""
    one_d = {}
    for bench in report["benchmarks"]:
        info = bench["extra_info"]
        if bench["name"].startswith("test_compiled_steps[") and "h_over_dx" not in info:
            name, n = bench["params"]["name"], info["n"]
            if n >= one_d.get(name, (0, 0))[0]:
                one_d[name] = (n, bench["stats"]["median"] / (n * info["steps"]))
    rows = []
    for bench in report["benchmarks"]:
        if not bench["name"].startswith(("test_2d_operator", "test_2d_runner_step")):
            continue
        info, median = bench["extra_info"], bench["stats"]["median"]
        name = bench["params"]["name"]
        per_cell = median / info["points"]
        rows.append({
            "solver": name, "what": "operator" if bench["name"].startswith("test_2d_operator") else "runner step",
            "n per side": info["n"], "median (ms)": 1e3 * median, "IQR (ms)": 1e3 * bench["stats"]["iqr"],
            "M cell-updates/s": 1e-6 / per_cell,
            "M pair evaluations/s": 1e-6 * info["pairs"] / median if info["pairs"] else float("nan"),
            "ratio to 1D per cell": per_cell / one_d[name][1] if name in one_d else float("nan"),
        })
    return pd.DataFrame(rows)


if __name__ == "__main__":
    with open(sys.argv[1]) as stream:
        report = json.load(stream)
    table, yard = ratio_table(report)
    if len(table):
        print(yard.to_markdown(index=False, floatfmt=".2f"))
        print()
        print(table.to_markdown(index=False, floatfmt=".2f"))
    two_d = table_2d(report)
    if len(two_d):
        print()
        print(two_d.to_markdown(index=False, floatfmt=".2f"))
