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
        cell_steps = info["n"] * info["steps"]
        name = bench["name"]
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


if __name__ == "__main__":
    with open(sys.argv[1]) as stream:
        table, yard = ratio_table(json.load(stream))
    print(yard.to_markdown(index=False, floatfmt=".2f"))
    print()
    print(table.to_markdown(index=False, floatfmt=".2f"))
