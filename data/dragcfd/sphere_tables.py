# SPDX-License-Identifier: GPL-3.0-or-later
"""The sphere validation tables of docs/results/dragcfd.md, from the CSVs `tandem drag-cfd` wrote here.

Reference: the standard drag curve of Clift, Grace & Weber (1978) as implemented by the Python
package `fluids` (fluids.drag.Clift, pip install fluids; independent of tandem's own Clift), and the
exact Stokes drag of two touching spheres (Stimson & Jeffery 1926 along the line of centres,
Goldman, Cox & Brenner 1966 across it): per sphere 0.645 and 0.716 of a lone sphere's; for the
time-averaged (transient) runs at Re 300 also Johnson & Patel (1999, J. Fluid Mech. 378): Cd 0.656,
lift 0.069, periodic shedding at St 0.137.

Run: python3 data/dragcfd/sphere_tables.py  (from the repository root)
"""
import csv
import os

from fluids.drag import Clift

HERE = os.path.dirname(os.path.abspath(__file__))


def rows(name):
    path = os.path.join(HERE, name)
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def case_table(title, data):
    print(f"\n### {title}\n")
    print("| Re | cells per d | domain (d) | cells | iterations | Cd CFD | Cd Clift (fluids) | error | mesh s | solve s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(data, key=lambda r: (float(r["re"]), int(r["cells_per_d"]), float(r["domain"]))):
        re, cd = float(r["re"]), float(r["cd"])
        ref = Clift(re)
        print(f"| {re:g} | {r['cells_per_d']} | {float(r['domain']):g} | {r['cells']} | {r['iterations']} | {cd:.4f} | {ref:.4f} "
              f"| {100 * (cd / ref - 1):+.2f} % | {float(r['mesh_s']):.0f} | {float(r['solve_s']):.0f} |")


def stokes_table():
    chain = rows("chain2-stokes.csv")
    lone = rows("chain2-stokes-sphere.csv")
    if not chain or not lone:
        print("\n(two touching spheres: not computed yet)")
        return
    cd_lone = float(lone[0]["cd"])
    print("\n### Two touching spheres, per-sphere drag over a lone sphere's (same sphere Re, mesh and domain)\n")
    print(f"Lone sphere at Re {float(lone[0]['re']):.4g}: Cd {cd_lone:.3f} (Clift {Clift(float(lone[0]['re'])):.3f}).\n")
    print("| flow | Re (d_v) | Re (sphere) | factor sphere 1 | factor sphere 2 | exact Stokes | error |")
    print("|---|---|---|---|---|---|---|")
    exact = {"z": 0.645, "x": 0.716}
    for r in chain:
        f = [float(v) / cd_lone for v in r["sphere_cd"].split(";")]
        o = r["orientation"]
        name = {"z": "along the line of centres", "x": "across it"}.get(o, o)
        mean = sum(f) / len(f)
        print(f"| {name} | {float(r['re']):g} | {float(r['re_sphere']):.4f} | {f[0]:.3f} | {f[1]:.3f} | {exact.get(o, float('nan'))} "
              f"| {100 * (mean / exact.get(o, float('nan')) - 1):+.1f} % |")


# Johnson & Patel (1999), sphere at Re 300: time-averaged Cd and lift coefficient.
JOHNSON_PATEL = {300.0: (0.656, 0.069)}


def transient_table(name, title):
    data = rows(name)
    if not data:
        print(f"\n({name}: not computed yet)")
        return
    steady = rows("sphere-validation.csv") + [r for r in rows("dataset.csv") if r["shape"] == "sphere"]
    print(f"\n### {title}\n")
    print("| Re | cells per d | cells | time steps | Cd time average | halves settled | lift | Cd Clift (fluids) | error | Johnson & Patel Cd, lift | error | steady Cd, lift (same mesh) | solve s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(data, key=lambda r: (float(r["re"]), int(r["cells_per_d"]))):
        re, cd = float(r["re"]), float(r["cd"])
        lift = sum(float(r[k]) ** 2 for k in ("lift_x", "lift_y", "lift_z")) ** 0.5
        ref = Clift(re)
        jp = JOHNSON_PATEL.get(re)
        jp_text = f"{jp[0]}, {jp[1]} | {100 * (cd / jp[0] - 1):+.2f} %" if jp else "- | -"
        same = [s for s in steady if float(s["re"]) == re and s["cells_per_d"] == r["cells_per_d"]]
        if same:
            s0 = same[0]
            s_lift = sum(float(s0[k]) ** 2 for k in ("lift_x", "lift_y", "lift_z")) ** 0.5
            st_text = f"{float(s0['cd']):.4f}, {s_lift:.3f}"
        else:
            st_text = "-"
        print(f"| {re:g} | {r['cells_per_d']} | {r['cells']} | {r['iterations']} | {cd:.4f} | {r['converged']} | {lift:.3f} | {ref:.4f} "
              f"| {100 * (cd / ref - 1):+.2f} % | {jp_text} | {st_text} | {float(r['solve_s']):.0f} |")


case_table("Validation at the default mesh (d/32 at the sphere, 3 layers)", rows("sphere-validation.csv"))
case_table("Mesh convergence at Re 100 (domain 32 d); the d/32 row is the validation's",
           rows("sphere-mesh.csv") + [r for r in rows("sphere-validation.csv") if float(r["re"]) == 100.0])
case_table("Domain size at Re 1 (d/32); the 32 d row is the validation's",
           rows("sphere-domain.csv") + [r for r in rows("sphere-validation.csv") if float(r["re"]) == 1.0])
case_table("The lone sphere in the shipped dataset (d/16)", [r for r in rows("dataset.csv") if r["shape"] == "sphere"])
stokes_table()
transient_table("sphere-transient.csv", "Time-averaged (transient, LUST) runs of the lone sphere, against the steady run of the same mesh")
transient_table("sphere-transient-linearupwind.csv", "The same with linearUpwind and the limited gradient, the steady runs' scheme (commit 2afe4ae)")
