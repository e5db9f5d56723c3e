#!/usr/bin/env python3
"""Lobar deposition against lobar volume: is the dose shared in proportion to gas volume?

One run of the case; for each lobe, its share of the lobar dose (conducting + alveolar deposits in the
lobe, of the sum over the five lobes) against its share of the lung gas volume. Points on the diagonal
receive dose in proportion to their volume; the ventilation share of each lobe (from the airflow) is
shown too, since ventilation, not volume, carries the aerosol.

    PYTHONPATH=build/python python3 examples/lobar_deposition.py --out lobar_deposition.png
"""
import matplotlib.pyplot as plt
import numpy as np

from _common import arguments, base_case, lungdose


def main():
    args = arguments(__doc__.splitlines()[0], "lobar_deposition.png")
    case = base_case(args)
    r = lungdose.run(case, threads=args.threads)
    dep = r.deposition
    volume = dep.lobe_volume_m3 / dep.lobe_volume_m3.sum()
    dose = dep.lobe_mass_kg / dep.lobe_mass_kg.sum()
    # Ventilation share: gas volume each lobe takes up from the start to end-inspiration.
    lv = r.flow.lobe_volume_m3
    taken = lv[r.flow.end_inspiration_step] - lv[0]
    ventilation = taken / taken.sum()

    fig, ax = plt.subplots(figsize=(5.5, 5))
    top = 1.15 * max(volume.max(), dose.max(), ventilation.max())
    ax.plot([0, top], [0, top], color="0.6", lw=1, label="dose in proportion to volume")
    ax.scatter(volume, dose, s=60, color="C0", zorder=3, label="lobar dose share")
    ax.scatter(volume, ventilation, s=30, marker="x", color="C3", zorder=3, label="lobar ventilation share")
    for name, x, y in zip(lungdose.LOBES, volume, dose):
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(6, -10))
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_aspect("equal")
    ax.set_xlabel("share of the lung gas volume")
    ax.set_ylabel("share of the lobar dose / of the ventilation")
    ax.set_title(f"Lobar deposition, MMAD {case['aerosol.mmad_um']} µm, {args.particles} particles")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    for name, v, d, q, n in zip(lungdose.LOBES, volume, dose, ventilation, dep.lobe_normalised):
        print(f"  {name}: volume {v:.3f}, dose {d:.3f}, ventilation {q:.3f}, normalised {n:.2f}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
