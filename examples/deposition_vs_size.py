#!/usr/bin/env python3
"""Regional deposition against particle size on one subject, next to the ICRP 66 fits.

Builds subject, tree and airflow once, then tracks a monodisperse aerosol of each size through the same
tree and flow (only aerosol keys change, so lungdose reuses both). Plots the fraction of the inhaled mass
deposited in the conducting airways (tracheobronchial) and in the alveolar region against the
aerodynamic diameter, with the ICRP 66 regional fits (Hinds 1999, eqs. 11.1-11.5; nose breathing,
data/reference/hinds_icrp66_fits.csv). lungdose models mouth breathing through a mouthpiece, so the
curves are compared in trend, not matched.

    PYTHONPATH=build/python python3 examples/deposition_vs_size.py --out deposition_vs_size.png
"""
import csv
import time

import matplotlib.pyplot as plt
import numpy as np

from _common import ROOT, arguments, base_case, lungdose


def icrp66_fits():
    with open(ROOT / "data" / "reference" / "hinds_icrp66_fits.csv") as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    col = lambda name: np.array([float(r[name]) for r in rows])  # noqa: E731
    return col("d_um"), col("tracheobronchial"), col("alveolar")


def main():
    args = arguments(__doc__.splitlines()[0], "deposition_vs_size.png")
    case = base_case(args)
    case["aerosol.distribution"] = "monodisperse"
    sizes_um = np.geomspace(0.5, 10.0, 12)
    t0 = time.perf_counter()
    subject = lungdose.build_subject(case, threads=args.threads)
    tree = lungdose.grow_tree(case, subject, threads=args.threads)
    flow = lungdose.solve_flow(case, tree, threads=args.threads)
    rows = []
    for d in sizes_um:
        case["aerosol.diameter_um"] = float(d)
        particles = lungdose.track(case, tree, flow, threads=args.threads)  # reuses tree and flow
        mb = lungdose.analyse(case, subject, tree, particles).summary["mass_balance"]
        rows.append((mb["mouth_throat"], mb["airways"], mb["alveolar"], mb["exhaled"]))
    mt, tb, al, ex = np.array(rows).T
    print(f"{len(sizes_um)} sizes x {args.particles} particles in {time.perf_counter() - t0:.1f} s")

    d_ref, tb_ref, al_ref = icrp66_fits()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(sizes_um, tb, "o-", color="C0", label="lungdose: conducting airways (TB)")
    ax.plot(sizes_um, al, "s-", color="C1", label="lungdose: alveolar")
    ax.plot(sizes_um, mt, "^-", color="C2", label="lungdose: mouth-throat")
    ax.plot(d_ref, tb_ref, "--", color="C0", label="ICRP 66 fit: tracheobronchial (nose)")
    ax.plot(d_ref, al_ref, "--", color="C1", label="ICRP 66 fit: alveolar (nose)")
    ax.set_xscale("log")
    ax.set_xlim(0.4, 12)
    ax.set_ylim(0, 1)
    ax.set_xlabel("aerodynamic diameter [µm]")
    ax.set_ylabel("fraction of the inhaled mass")
    ax.set_title(f"Deposition vs size, mouth breathing: {case['breathing.tidal_volume_mL']:.0f} mL at "
                 f"{case['breathing.inhalation_flow_L_per_min']:.0f} L/min\n"
                 f"monodisperse, {args.particles} particles per size", fontsize=11)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    for d, a, b, c in zip(sizes_um, mt, tb, al):
        print(f"  {d:6.2f} um: mouth-throat {a:.3f}, airways {b:.3f}, alveolar {c:.3f}")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
