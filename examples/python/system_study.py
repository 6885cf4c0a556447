#!/usr/bin/env python3
"""A system study with the hotpress chain FMU: a sweep over materials x
hot-wall temperature x stroke, run in parallel with Dask distributed.

Each task simulates one press stroke with fmpy and returns the final stress
and heat flow. Here a LocalCluster of 2 worker processes runs them; for a
sweep that outgrows one machine, start a scheduler and workers elsewhere and
pass its address (--scheduler tcp://host:8786): the code does not change.

    python examples/python/system_study.py [--fmu ...] [--scheduler ADDRESS]
        [--out system_study.png] [--quick]

Writes one table (CSV, one row per case) and one plot (stress and heat flow
against stroke, one panel per material, one line per temperature).
"""

import argparse
import csv
import itertools
import os
import pathlib
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


def default_fmu():
    d = pathlib.Path(os.environ.get("HOTPRESS_FMU_DIR", ROOT / "target" / "fmu"))
    return str(d / "fmi2" / "hotpress_chain.fmu")


_EXTRACTED = {}


def run_case(fmu_path, material, t_hot, strain, particles=10, radius=3.175e-3, steps=20):
    """One press stroke to `strain` with the hot wall ramped to `t_hot`; runs on a worker."""
    from fmpy import extract, simulate_fmu  # imported on the worker

    # unzip once per worker process, not once per case
    if fmu_path not in _EXTRACTED:
        _EXTRACTED[fmu_path] = extract(fmu_path)

    l0 = 2 * particles * radius
    t = np.array([0.0, 0.8, 1.0])
    sig = np.array(
        list(zip(t, [0.0] * 3, [293.0] * 3, [0.0, strain * l0, strain * l0], [293.0, t_hot, t_hot])),
        dtype=[("time", float), ("left.displacement", float), ("left.temperature", float),
               ("right.displacement", float), ("right.temperature", float)],
    )
    t0 = time.perf_counter()
    r = simulate_fmu(_EXTRACTED[fmu_path], stop_time=1.0, output_interval=1.0 / steps, input=sig,
                     start_values={"material": material, "n_particles": particles, "radius": radius},
                     output=["stress", "left.heat_flow", "converged"], terminate=True)
    return {
        "material": material,
        "t_hot_k": t_hot,
        "strain": strain,
        "stress_pa": float(r["stress"][-1]),
        "heat_flow_w": float(r["left.heat_flow"][-1]),
        "converged": bool(np.all(r["converged"])),
        "wall_time_s": time.perf_counter() - t0,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=default_fmu())
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster of 2 workers)")
    ap.add_argument("--out", default="system_study.png")
    ap.add_argument("--quick", action="store_true", help="a 2 x 2 x 2 sweep (for tests)")
    a = ap.parse_args()

    from dask.distributed import Client, LocalCluster

    materials = ["ss304", "aluminium", "teflon"]
    temps = [293.0, 373.0, 473.0]
    strains = [0.005, 0.01, 0.02, 0.03]
    if a.quick:
        materials, temps, strains = materials[:2], temps[::2], strains[:2]
    cases = list(itertools.product(materials, temps, strains))

    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        futures = [client.submit(run_case, a.fmu, m, t, s, pure=False) for m, t, s in cases]
        rows = client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    rows.sort(key=lambda r: (r["material"], r["t_hot_k"], r["strain"]))
    csv_path = pathlib.Path(a.out).with_suffix(".csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    fig, ax = plt.subplots(2, len(materials), figsize=(4 * len(materials), 6), squeeze=False)
    for j, m in enumerate(materials):
        for t in temps:
            sel = [r for r in rows if r["material"] == m and r["t_hot_k"] == t]
            x = [r["strain"] * 100 for r in sel]
            ax[0][j].plot(x, [r["stress_pa"] / 1e6 for r in sel], marker="o", label=f"{t:g} K")
            ax[1][j].plot(x, [r["heat_flow_w"] * 1e3 for r in sel], marker="o", label=f"{t:g} K")
        ax[0][j].set_title(m)
        ax[0][j].set_ylabel("stress (MPa)")
        ax[1][j].set_ylabel("heat flow (mW)")
        ax[1][j].set_xlabel("stroke: compaction (%)")
        ax[0][j].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"{len(rows)} cases on {'scheduler ' + a.scheduler if a.scheduler else 'a LocalCluster of 2 workers'}: "
          f"{csv_path}, {a.out}; all converged: {all(r['converged'] for r in rows)}")


if __name__ == "__main__":
    main()
