#!/usr/bin/env python3
"""Golden vectors for the Earth-albedo cell model of host_sim/src/env/albedo.cpp.

What: Basilisk's albedo module (Basilisk.simulation.albedo, the C++ model of
AVSLab's astrodynamics framework: per-cell f1 f2 f3 dA / (pi d^2) sums over a
latitude/longitude grid) at 60 random geometries, each with four instrument
normals (90 deg half field of view), on two 180 x 288 grids: a uniform
reflectivity 0.3 (ALBEDO_AVG) and a synthetic pattern read from a CSV
(ALBEDO_DATA),
    rho(lat, lon) = round(0.35 + 0.2 sin(lat) cos(2 lon) + 0.1 cos(3 lat) sin(lon), 6)
at the cell centres. The planet is Basilisk's "venus" (a sphere of
REQ_VENUS = 6051.8 km: Basilisk's Earth uses an authalic sphere with
authalic-latitude cell boundaries, which the cell model does not); the test
runs the simulator's model with that radius. The Sun is put 1e20 m away so that
Basilisk's per-cell Sun direction equals the cell model's parallel rays to
1e-13. The planet frame is the inertial frame (identity J20002Pfix), the
spacecraft attitude the identity, so positions and normals are given in one
frame. For each row the CSV holds the grid, the planet radius, the spacecraft
position, the Sun direction, the instrument normal, and Basilisk's
albedoAtInstrumentMax (sum over the cells, no instrument cosine) and
albedoAtInstrument (with the cosine), both as fractions of the solar flux: the
simulator's irradiance_W_m2 / E_AM0 and sensor irradiance / E_AM0.

Package: bsk 2.12.1 (Basilisk), numpy (tools/golden/requirements.txt). Run from
the repository root, with a venv that has bsk:
    python3 -m venv build/venv-bsk && build/venv-bsk/bin/pip install bsk==2.12.1
    build/venv-bsk/bin/python tools/golden/gen_albedo.py
Writes tests/golden/sim/albedo_basilisk.csv.
"""

import math
import os
import random
import tempfile

import numpy as np
from Basilisk.architecture import messaging
from Basilisk.simulation import albedo
from Basilisk.utilities import astroFunctions

ROWS, COLS = 180, 288
OUT = "tests/golden/sim/albedo_basilisk.csv"


def synthetic_grid():
    g = np.zeros((ROWS, COLS))
    for i in range(ROWS):
        lat = (-90.0 + (i + 0.5) * 180.0 / ROWS) * math.pi / 180.0
        for j in range(COLS):
            lon = (-180.0 + (j + 0.5) * 360.0 / COLS) * math.pi / 180.0
            v = 0.35 + 0.2 * math.sin(lat) * math.cos(2.0 * lon) + 0.1 * math.cos(3.0 * lat) * math.sin(lon)
            g[i, j] = round(v, 6)
    return g


def unit(rng):
    while True:
        v = np.array([rng.gauss(0, 1) for _ in range(3)])
        n = np.linalg.norm(v)
        if n > 1e-3:
            return v / n


def run_case(model, data_dir, r, s_hat, normals):
    alb = albedo.Albedo()
    pl = messaging.SpicePlanetStateMsgPayload()
    pl.PositionVector = [0.0, 0.0, 0.0]
    pl.PlanetName = "venus"
    pl.J20002Pfix = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    pl_msg = messaging.SpicePlanetStateMsg().write(pl)
    sun = messaging.SpicePlanetStateMsgPayload()
    sun.PositionVector = list(1e20 * s_hat)
    sun_msg = messaging.SpicePlanetStateMsg().write(sun)
    sc = messaging.SCStatesMsgPayload()
    sc.r_BN_N = list(r)
    sc.sigma_BN = [0.0, 0.0, 0.0]
    sc_msg = messaging.SCStatesMsg().write(sc)
    alb.spacecraftStateInMsg.subscribeTo(sc_msg)
    alb.sunPositionInMsg.subscribeTo(sun_msg)
    if model == "uniform":
        alb.addPlanetandAlbedoAverageModel(pl_msg, 0.3, ROWS, COLS)
    else:
        alb.addPlanetandAlbedoDataModel(pl_msg, data_dir, "synthetic.csv")
    for n in normals:
        cfg = albedo.instConfig_t()
        cfg.fov = math.pi / 2.0
        cfg.nHat_B = list(n)
        cfg.r_IB_B = [0.0, 0.0, 0.0]
        alb.addInstrumentConfig(cfg)
    alb.Reset(0)
    alb.UpdateState(0)
    return [alb.albOutMsgs[k].read() for k in range(len(normals))]


def main():
    rng = random.Random(20270315)
    radius = 6051.8e3  # Basilisk REQ_VENUS [m]
    grid = synthetic_grid()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "synthetic.csv"), "w") as f:
            for i in range(ROWS):
                f.write(",".join("%.6f" % v for v in grid[i]) + "\n")
        for case in range(60):
            h = rng.uniform(250e3, 2000e3) if case % 3 else rng.uniform(2000e3, 36000e3)
            r_hat = unit(rng)
            r = (radius + h) * r_hat
            # Mostly a sunlit cap, sometimes near the terminator or dark.
            s_hat = unit(rng)
            if case % 4 == 0:
                s_hat = r_hat + 0.3 * unit(rng)
                s_hat = s_hat / np.linalg.norm(s_hat)
            normals = [-r_hat, unit(rng), unit(rng), unit(rng)]
            for model in ("uniform", "synthetic"):
                outs = run_case(model, d, r, s_hat, normals)
                for n, o in zip(normals, outs):
                    rows.append((case, model, radius, r, s_hat, n, o.albedoAtInstrumentMax,
                                 o.albedoAtInstrument))
    with open(OUT, "w") as f:
        f.write("# Basilisk (bsk 2.12.1) albedo module, tools/golden/gen_albedo.py; 180 x 288 grid, "
                "planet sphere 6051.8 km, Sun at 1e20 m\n")
        f.write("# grid synthetic: rho = round(0.35 + 0.2 sin(lat) cos(2 lon) + 0.1 cos(3 lat) sin(lon), 6)\n")
        f.write("case,grid,radius_m,r_x_m,r_y_m,r_z_m,s_x,s_y,s_z,n_x,n_y,n_z,ratio_total,ratio_sensor\n")
        for (case, model, rad, r, s, n, tot, sen) in rows:
            f.write("%d,%s,%.1f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n"
                    % (case, model, rad, r[0], r[1], r[2], s[0], s[1], s[2], n[0], n[1], n[2], tot, sen))
    print("wrote %d rows to %s" % (len(rows), OUT))


if __name__ == "__main__":
    main()
