#!/usr/bin/env python3
"""Writes a copy of an OBJ mesh with Gaussian noise on every vertex position (isotropic, sigma in
metres, seeded) and its normals dropped, so that relume recomputes them from the noisy surface.
UVs and faces are kept: the copy shares the original's UV layout, which lets `relume evaluate`
compare refined normals with the original's (issue: normals within half the perturbed error).

    scripts/perturb_mesh.py truth/mesh.obj noisy.obj --sigma 0.0005 --seed 1
"""
import argparse
import os
import random
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("source")
    parser.add_argument("target")
    parser.add_argument("--sigma", type=float, default=0.0005, help="noise in metres (0.5 mm)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    out = []
    try:
        lines = open(args.source).read().splitlines()
    except OSError as e:
        sys.exit(f"perturb_mesh: {args.source}: {e.strerror}")
    for line in lines:
        if line.startswith("v "):
            x, y, z = (float(c) for c in line.split()[1:4])
            x, y, z = (c + rng.gauss(0.0, args.sigma) for c in (x, y, z))
            out.append(f"v {x:.7f} {y:.7f} {z:.7f}")
        elif line.startswith("vn "):
            continue
        elif line.startswith("f "):
            corners = [c.split("/") for c in line.split()[1:]]
            out.append("f " + " ".join(f"{c[0]}/{c[1]}" if len(c) > 1 and c[1] else c[0]
                                       for c in corners))
        else:
            out.append(line)
    with open(args.target + ".tmp", "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(args.target + ".tmp", args.target)


if __name__ == "__main__":
    main()
