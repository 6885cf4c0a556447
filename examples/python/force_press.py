#!/usr/bin/env python3
"""A force-controlled press through the hotpress rod FMU with fmpy.

A press is often driven by its force, not its stroke. The rod FMU (the
continuum standing for a chain of spheres, chapters 4-5) takes a force at
its right end when `right.force_given` is on: the force ramps up as an
input signal while the right end heats up, the left end stays at rest and
at 293 K, and the FMU reports where the pressed end goes
(`right.end_displacement`). Plots the stroke and the heat flow into the
cold end against the force, and writes the table as CSV.

    python examples/python/force_press.py [--fmu target/fmu/fmi2/hotpress_rod.fmu]
        [--material ss304] [--particles 1000] [--force 2000] [--t-hot 600] [--out force_press.png]

With a force given, the rod's compaction follows the Hertz law of its
contacts (stress ~ strain^(3/2)) plus the thermal expansion the heated end
drives (the rod's alpha~, eq. 5.26).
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
    return str(d / "fmi2" / "hotpress_rod.fmu")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=default_fmu())
    ap.add_argument("--material", default="ss304", choices=["ss304", "aluminium", "teflon"])
    ap.add_argument("--particles", type=int, default=1000)
    ap.add_argument("--radius", type=float, default=3.175e-3)
    ap.add_argument("--force", type=float, default=2000.0, help="press force at the end of the ramp (N)")
    ap.add_argument("--t-hot", type=float, default=600.0, help="right-end temperature at the end of the ramp (K)")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--out", default="force_press.png")
    a = ap.parse_args()

    l0 = 2 * a.particles * a.radius
    t = np.linspace(0.0, 1.0, 11)
    # the force ramps from 1% of the final force: an unloaded rod has no
    # stiffness to be pressed from (its contacts are Hertzian)
    force = a.force * (0.01 + 0.99 * t)
    zero = 0.0 * t
    # every input in the signal (fmpy warns of the missing ones); the
    # switches decide which each end reads: the right end its force
    columns = {
        "left.displacement": zero,
        "left.temperature": zero + 293.0,
        "right.displacement": zero,
        "right.temperature": 293.0 + (a.t_hot - 293.0) * t,
        "left.applied_force": zero,
        "right.applied_force": force,
        "left.applied_heat_flow": zero,
        "right.applied_heat_flow": zero,
    }
    signal = np.array(
        list(zip(t, *columns.values())),
        dtype=[("time", float)] + [(name, float) for name in columns],
    )
    r = simulate_fmu(
        a.fmu,
        stop_time=1.0,
        output_interval=1.0 / a.steps,
        input=signal,
        start_values={"material": a.material, "n_particles": a.particles, "radius": a.radius,
                      "right.force_given": True, "right.applied_force": force[0]},
        output=["right.force", "right.end_displacement", "left.heat_flow", "stress", "converged", "contact"],
    )
    strain = r["right.end_displacement"] / l0

    csv_path = pathlib.Path(a.out).with_suffix(".csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "force_n", "end_displacement_m", "strain", "stress_pa", "heat_flow_w"])
        for row in zip(r["time"], r["right.force"], r["right.end_displacement"], strain, r["stress"], r["left.heat_flow"]):
            w.writerow(row)

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(r["right.force"], strain * 100)
    ax[0].set_xlabel("press force (N)")
    ax[0].set_ylabel("stroke: compaction (%)")
    ax[1].plot(r["right.force"], r["left.heat_flow"] * 1e3)
    ax[1].set_xlabel("press force (N)")
    ax[1].set_ylabel("heat flow into the cold end (mW)")
    fig.suptitle(f"rod for {a.particles} {a.material} spheres, R = {a.radius * 1e3:g} mm, hot end to {a.t_hot:g} K")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    ok = bool(np.all(r["converged"]) and np.all(r["contact"]))
    print(f"{a.out}, {csv_path}: at {r['right.force'][-1]:.4e} N the end moved {r['right.end_displacement'][-1]:.4e} m "
          f"({strain[-1] * 100:.3f}%), heat flow {r['left.heat_flow'][-1]:.4e} W, all converged: {ok}")


if __name__ == "__main__":
    main()
