"""Shared command line of the examples: --particles, --threads, --out; and the lungdose import from
an installed package or from the build folder of this checkout."""
import argparse
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # headless: the examples write PNG files

ROOT = pathlib.Path(__file__).resolve().parent.parent
try:
    import lungdose  # noqa: F401  (installed, or PYTHONPATH=build/python)
except ImportError:
    sys.path.insert(0, str(ROOT / "build" / "python"))
    import lungdose  # noqa: F401


def arguments(description, default_png, particles=20000):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--particles", type=int, default=particles, help=f"particles per case (default {particles})")
    p.add_argument("--threads", type=int, default=0, help="OpenMP threads (default: all cores)")
    p.add_argument("--voxel-mm", type=float, default=2.0, help="voxel size of the synthetic subject [mm] (default 2)")
    p.add_argument("--out", default=default_png, help=f"PNG to write (default {default_png})")
    args = p.parse_args()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    return args


def base_case(args):
    case = lungdose.Case()
    case.update({"particles.count": args.particles, "subject.synthetic.voxel_size_mm": args.voxel_mm})
    return case
