#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Terminal velocity of the settling sphere against cell size, with and without the
self-induced velocity correction (coupling.self_induced): docs/results/fine-mesh.{csv,md}.

The case is tutorials/settling (d = 100 um, rho_p = 3000, rho_f = 10, nu = 1e-5, DiFeliceDrag,
Archimedes), on a shorter box (10 x 15 x 10 mm instead of 10 x 50 x 10 mm, so that cells of
1.5 d stay affordable) with the sphere starting 1.5 mm below the top, void fraction "divided"
(the scene report says "centre" needs cells >= 3 d). The terminal velocity is the mean particle
velocity over t = T0..T1 from series.csv; the reference is the force balance of the same law
evaluated here (Di Felice 1994 at eps = 1: Cd = (0.63 + 4.8 / sqrt(Re))^2), not tandem's own
code. Usage: python3 scripts/fine-mesh-table.py [--tandem target/release/tandem] [--only 5,2.5]
"""
import argparse, csv, math, os, re, shutil, subprocess, sys, time

D, RHO_P, RHO_F, NU, G = 1e-4, 3000.0, 10.0, 1e-5, 9.81
WIDTH, HEIGHT, START_BELOW_TOP = 0.01, 0.015, 0.0015
END, T0, T1 = 0.09, 0.075, 0.09


def terminal_force_balance():
    w = (RHO_P - RHO_F) * math.pi / 6 * D**3 * G
    def drag(u):
        re = D * u / NU
        cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
        return 0.5 * RHO_F * u * u * cd * math.pi / 4 * D * D
    lo, hi = 1e-6, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if drag(mid) < w else (lo, mid)
    return 0.5 * (lo + hi)


def make_case(root, tut, cells_per_d, corrected):
    case = os.path.join(root, "case")
    shutil.copytree(os.path.join(tut, "CFD"), os.path.join(case, "CFD"))
    shutil.copytree(os.path.join(tut, "DEM"), os.path.join(case, "DEM"))
    dx = cells_per_d * D
    nx, ny = round(WIDTH / dx), round(HEIGHT / dx)
    bm = os.path.join(case, "CFD/system/blockMeshDict")
    text = open(bm).read()
    text = text.replace("(4 20 4)", f"({nx} {ny} {nx})").replace("0.5 0.45)", f"{HEIGHT * 10} 0.45)").replace("0.5 0.55)", f"{HEIGHT * 10} 0.55)")
    open(bm, "w").write(text)
    dem = os.path.join(case, "DEM/in.liggghts")
    t = open(dem).read()
    t = t.replace("0 0.05 0.045 0.055 units box", f"0 {HEIGHT} 0.045 0.055 units box")
    t = t.replace("yplane 0.05", f"yplane {HEIGHT}")
    t = t.replace("create_atoms    1 single 0.05 0.025  0.05", f"create_atoms    1 single 0.05 {HEIGHT - START_BELOW_TOP}  0.05")
    open(dem, "w").write(t)
    toml = open(os.path.join(tut, "case.toml")).read()
    toml = toml.replace("end_time = 0.15", f"end_time = {END}")
    toml = toml.replace('model = "centre"', 'model = "divided"')
    toml = toml.replace('momentum = "implicit"', 'momentum = "implicit"\nself_induced = "%s"' % ("transient_stokeslet" if corrected else "off"))
    toml = re.sub(r"\[check\][^\[]*", "", toml)
    toml = toml.replace("particle_vtk_every = 50", "particle_vtk_every = 0")
    open(os.path.join(case, "case.toml"), "w").write(toml)
    return os.path.join(case, "case.toml"), nx * ny * nx


def mean_velocity(run):
    rows = list(csv.DictReader(open(os.path.join(run, "series.csv"))))
    col = next(k for k in rows[0] if k.startswith("v_mean_y"))
    v = [-float(r[col]) for r in rows if T0 <= float(r[next(iter(r))]) <= T1 + 1e-12]
    return sum(v) / len(v)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tandem", default="target/release/tandem")
    ap.add_argument("--only", default="5,3.33,2.5,2,1.5")
    ap.add_argument("--work", default="/tmp/fine-mesh")
    ap.add_argument("--out", default="docs/results/fine-mesh.csv")
    a = ap.parse_args()
    vt = terminal_force_balance()
    tut = os.path.abspath("tutorials/settling")
    rows = []
    if os.path.exists(a.out):
        rows = list(csv.DictReader(open(a.out)))
    for c in [float(x) for x in a.only.split(",")]:
        for corrected in (False, True):
            root = os.path.join(a.work, f"c{c}-{'on' if corrected else 'off'}")
            shutil.rmtree(root, ignore_errors=True)
            os.makedirs(root)
            toml, ncells = make_case(root, tut, c, corrected)
            run = os.path.join(root, "run")
            t = time.time()
            p = subprocess.run(["nice", a.tandem, "run", toml, "--out", run, "--plain"], capture_output=True, text=True)
            wall = time.time() - t
            if p.returncode != 0:
                print(p.stdout[-2000:], p.stderr[-2000:], file=sys.stderr)
                continue
            v = mean_velocity(run)
            row = {"cell_over_d": c, "cells": ncells, "self_induced": "transient_stokeslet" if corrected else "off",
                   "terminal_m_s": f"{v:.6g}", "force_balance_m_s": f"{vt:.6g}", "error_pct": f"{100 * (v / vt - 1):.2f}", "wall_s": f"{wall:.0f}"}
            rows = [r for r in rows if not (float(r["cell_over_d"]) == c and r["self_induced"] == row["self_induced"])] + [row]
            print(row, flush=True)
            rows.sort(key=lambda r: (-float(r["cell_over_d"]), r["self_induced"]))
            with open(a.out, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(row))
                w.writeheader()
                w.writerows(rows)


if __name__ == "__main__":
    main()
