"""Burst-and-coast against continuous swimming from Python (the paper's Fig. 7 on our 2D database).

Run after `pip install ./python matplotlib`:

    python examples/gaits.py [OUT.png]

It loads the shipped database (data/2d-64: 40 bursts and a coast at 64 cells per body length),
finds the most economical burst-and-coast and continuous gaits at 1-5 body lengths per second,
prints them as a table, and plots the costs of transport of both against speed with the relative
saving, and one optimal gait's velocity over three cycles.
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import burstcoast as bc  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "gaits.png"

db = bc.Database.load(pathlib.Path(__file__).resolve().parents[1] / "data" / "2d-64")
speeds = np.arange(1.0, 5.01, 0.5)
found = bc.optimize(db, speeds, method="scan")
print(found.note)
print(f"{'U [L/s]':>8} {'f_BC [Hz]':>10} {'A_BC [L]':>9} {'CoT_BC':>9} {'f_C [Hz]':>9} {'CoT_C':>9} {'saving':>7}")
saving = 1 - found.burst_coast["cot"] / found.continuous["cot"]
for i, u in enumerate(found.target):
    print(
        f"{u:8.2f} {found.burst_coast['f'][i]:10.2f} {found.burst_coast['A'][i]:9.3f} "
        f"{found.burst_coast['cot'][i]:9.4f} {found.continuous['f'][i]:9.2f} "
        f"{found.continuous['cot'][i]:9.4f} {saving[i]:7.1%}"
    )

at = int(np.argmin(abs(found.target - 3.0)))
bc_gait = {k: v[at] for k, v in found.burst_coast.items()}
gait = bc.assemble(db, bc_gait["f"], bc_gait["A"], bc_gait["upper"], bc_gait["lower"])

fig, (costs, velocity) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
costs.plot(found.target, found.burst_coast["cot"], "o-", label="burst-and-coast (optimal)")
costs.plot(found.target, found.continuous["cot"], "s--", label="continuous (optimal)")
costs.set(xlabel="mean speed [L/s]", ylabel="cost of transport [1]", yscale="log", title=db.name)
costs.legend()
t, u = gait.series["time"], gait.series["velocity"]
floor = 0.95 * u.min()
velocity.plot(t, u, color="k")
velocity.fill_between(t, floor, u, where=gait.series["bursting"], alpha=0.3, label="burst")
velocity.set_ylim(bottom=floor)
velocity.axhline(gait.summary["mean_speed"], ls=":", color="grey", label="mean speed")
velocity.set(
    xlabel="time [s]",
    ylabel="speed [L/s]",
    title=f"optimal gait at {found.target[at]:.1f} L/s: f = {gait.summary['f']:.1f} Hz, A = {gait.summary['A']:.2f} L",
)
velocity.legend()
fig.savefig(out, dpi=150)
print(f"wrote {out}")
