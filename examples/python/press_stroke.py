#!/usr/bin/env python3
"""A press stroke through the hotpress chain FMU with fmpy.

The right wall moves into the bed and heats up (a ramp as an input signal);
the left wall stays at rest and at 293 K. Plots the stress and the heat flow
into the cold wall against the stroke and writes the table as CSV.

    python examples/python/press_stroke.py [--fmu target/fmu/fmi2/hotpress_chain.fmu]
        [--material teflon] [--strain 0.03] [--t-hot 450] [--out press_stroke.png]

fmpy sets the inputs at the start of each communication step and the FMU
solves the equilibrium at those values at the step's end, so with a ramp
each output lags the signal by one step: use small steps (here 200).
"""

import argparse
import csv
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]


def default_fmu():
    d = pathlib.Path(os.environ.get("HOTPRESS_FMU_DIR", ROOT / "target" / "fmu"))
    return str(d / "fmi2" / "hotpress_chain.fmu")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=default_fmu())
    ap.add_argument("--material", default="teflon", choices=["ss304", "aluminium", "teflon"])
    ap.add_argument("--particles", type=int, default=20)
    ap.add_argument("--radius", type=float, default=3.175e-3)
    ap.add_argument("--strain", type=float, default=0.03, help="final compaction of the stroke")
    ap.add_argument("--t-hot", type=float, default=450.0, help="right-wall temperature at the end of the stroke (K)")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--out", default="press_stroke.png")
    a = ap.parse_args()

    l0 = 2 * a.particles * a.radius
    t = np.linspace(0.0, 1.0, 11)
    signal = np.array(
        list(zip(t, 0.0 * t, 293.0 + 0.0 * t, a.strain * l0 * t, 293.0 + (a.t_hot - 293.0) * t)),
        dtype=[("time", float), ("left.displacement", float), ("left.temperature", float),
               ("right.displacement", float), ("right.temperature", float)],
    )
    r = simulate_fmu(
        a.fmu,
        stop_time=1.0,
        output_interval=1.0 / a.steps,
        input=signal,
        start_values={"material": a.material, "n_particles": a.particles, "radius": a.radius},
        output=["stress", "left.heat_flow", "right.heat_flow", "converged", "newton_iterations"],
    )
    # the load each output belongs to: the input at the start of its step
    time = r["time"]
    applied = np.clip(time - 1.0 / a.steps, 0.0, None)
    strain = a.strain * applied
    t_hot = 293.0 + (a.t_hot - 293.0) * applied

    csv_path = pathlib.Path(a.out).with_suffix(".csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "strain", "t_hot_k", "stress_pa", "heat_flow_w", "newton_iterations"])
        for row in zip(time, strain, t_hot, r["stress"], r["left.heat_flow"], r["newton_iterations"]):
            w.writerow(row)

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(strain * 100, r["stress"] / 1e6)
    ax[0].set_xlabel("stroke: compaction (%)")
    ax[0].set_ylabel("stress (MPa)")
    ax[1].plot(strain * 100, r["left.heat_flow"] * 1e3)
    ax[1].set_xlabel("stroke: compaction (%)")
    ax[1].set_ylabel("heat flow into the cold wall (mW)")
    fig.suptitle(f"{a.particles} {a.material} spheres, R = {a.radius * 1e3:g} mm, hot wall to {a.t_hot:g} K")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"{a.out}, {csv_path}: final stress {r['stress'][-1]:.4e} Pa, heat flow {r['left.heat_flow'][-1]:.4e} W, "
          f"all converged: {bool(np.all(r['converged']))}")


if __name__ == "__main__":
    main()
