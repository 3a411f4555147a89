"""L2 and max relative error of a PySPH Poiseuille run against the Morris et al. 1997 series,
with the norms sph uses (docs/case-format.md, Error norms): over fluid particles, u = x-velocity,
l2 = sqrt(sum (u - u_exact)^2 / sum u_exact^2), max = max|u - u_exact| / max|u_exact|.

usage: python pysph_error.py OUTPUT_DIR      (prints one JSON line)
Parameters of PySPH 1.0b2's examples/poiseuille.py: channel width 1, nu = 0.01, F = 1e-5.
"""
import json
import sys

import numpy as np
from pysph.solver.utils import get_files, load

L, NU, F, TERMS = 1.0, 0.01, 1e-5, 200


def exact(y, t):
    u = F / (2 * NU) * y * (L - y)
    for n in range(TERMS):
        k = 2 * n + 1
        u -= (4 * F * L**2 / (NU * np.pi**3 * k**3) * np.sin(k * np.pi * y / L)
              * np.exp(-k * k * np.pi**2 * NU * t / L**2))
    return u


def main():
    data = load(get_files(sys.argv[1], "poiseuille")[-1])
    t = float(data["solver_data"]["t"])
    fluid = data["arrays"]["fluid"]
    real = fluid.tag == 0 if "tag" in fluid.properties else slice(None)
    u, ue = fluid.u[real], exact(fluid.y[real], t)
    channel = data["arrays"]["channel"]
    walls = int(np.sum(channel.tag == 0)) if "tag" in channel.properties \
        else channel.get_number_of_particles()
    print(json.dumps({
        "time": t,
        "steps": int(data["solver_data"]["count"]),
        "particles": int(len(u)) + walls,
        "l2_relative": float(np.sqrt(np.sum((u - ue) ** 2) / np.sum(ue ** 2))),
        "max_relative": float(np.max(np.abs(u - ue)) / np.max(np.abs(ue))),
    }))


main()
