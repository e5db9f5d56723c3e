#!/usr/bin/env python3
"""Deposition per airway generation: mass and surface density down the conducting tree.

One run of the case; conducting-airway deposits (wall + carina) per generation as a fraction of the
inhaled mass, next to the number of airways per generation; and the surface density (deposited mass per
wall area 2 pi r L of the generation), as a fraction of the inhaled mass per cm^2 of airway wall, so that
it does not depend on the dose.

    PYTHONPATH=build/python python3 examples/generation_profile.py --out generation_profile.png
"""
import matplotlib.pyplot as plt
import numpy as np

from _common import arguments, base_case, lungdose

CM2_PER_M2 = 1e4


def main():
    args = arguments(__doc__.splitlines()[0], "generation_profile.png")
    case = base_case(args)
    r = lungdose.run(case, threads=args.threads)
    dep, tree = r.deposition, r.tree
    gens = np.arange(len(dep.generation_mass_kg))
    fraction = dep.generation_mass_kg / dep.inhaled_mass_kg
    area_cm2 = dep.generation_area_m2 * CM2_PER_M2
    hit = (dep.generation_mass_kg > 0) & (area_cm2 > 0)  # generations without deposits are left out (log axis)
    density = fraction[hit] / area_cm2[hit]
    airways = np.bincount(tree.generation, minlength=len(gens))[: len(gens)]

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
    ax1.bar(gens, fraction, color="C0")
    ax1.set_ylabel("fraction of the inhaled mass")
    ax1.set_title(f"Conducting-airway deposition per generation\nMMAD {case['aerosol.mmad_um']} µm, "
                  f"{args.particles} particles", fontsize=11)
    ax1.grid(True, axis="y", alpha=0.3)
    ax1b = ax1.twinx()
    ax1b.plot(gens, airways, "k.-", lw=1, label="airways per generation")
    ax1b.set_yscale("log")
    ax1b.set_ylabel("airways")
    ax1b.legend(fontsize=8, loc="upper left")
    ax2.semilogy(gens[hit], density, "o-", color="C1")
    ax2.set_xlabel("generation (0 = trachea)")
    ax2.set_ylabel("surface density\n[fraction of inhaled mass per cm²]")
    ax2.set_xticks(gens)
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    top = np.argsort(fraction)[::-1][:3]
    print("  largest shares: " + ", ".join(f"generation {g}: {fraction[g]:.4f}" for g in top))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
