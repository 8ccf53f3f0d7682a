// SPDX-License-Identifier: GPL-3.0-or-later
//! Tests of the per-clump laws, the registry and the voidage correction. References: tables of
//! tests/fixtures/clumps/make_tables.py (published formulas evaluated in Python), the sphere
//! laws of `crate::drag` (themselves tested against `fluids` and published forms), and limits
//! by hand. Tolerances of 1e-12 are rounding: the same formula evaluated in a different order
//! (Cd Re instead of Cd, exp(ln 10 x) instead of 10^x, eps^(1 - chi) eps instead of eps^(2 - chi)).
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use super::*;
use crate::drag::{self, DragInput, DragLaw, ParamValue};

pub(super) fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

pub(super) fn table(dir: &str, name: &str) -> Vec<Vec<f64>> {
    let p = fixtures().join(dir).join(name);
    let text = std::fs::read_to_string(&p).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.trim().parse::<f64>().unwrap())
                .collect()
        })
        .collect()
}

pub(super) fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A slip of magnitude `slip` along an oblique direction: only |ur| may matter.
pub(super) fn oblique(slip: f64) -> [f64; 3] {
    [2.0f64, -3.0, 6.0].map(|x| x / 7.0 * slip)
}

pub(super) const RHO: f64 = 998.0;
pub(super) const NU: f64 = 1e-6;

pub(super) fn clump(d_v: f64, shape: (f64, f64, f64), eps: f64, slip: f64) -> ClumpFlow {
    ClumpFlow {
        d_v,
        sphericity: shape.0,
        phi_perp: shape.1,
        phi_par: shape.2,
        eps,
        ur: oblique(slip),
        rho_f: RHO,
        nu: NU,
    }
}

pub(super) fn params(p: &[(&str, &str)]) -> LawParams {
    p.iter()
        .map(|(k, v)| (k.to_string(), ParamValue::Text(v.to_string())))
        .collect()
}

pub(super) fn build(word: &str, model: ModelType, p: &[(&str, &str)]) -> ClumpDrag {
    by_name(word, model, &params(p), &fixtures().join("clumps")).unwrap()
}

pub(super) fn per_clump(word: &str, model: ModelType, p: &[(&str, &str)]) -> Box<dyn PerClumpLaw> {
    match build(word, model, p) {
        ClumpDrag::PerClump(l) => l,
        ClumpDrag::PerSphere(l) => panic!("{} is per sphere", l.name()),
    }
}

pub(super) fn sphere_input(d: f64, eps: f64, slip: f64) -> DragInput {
    DragInput {
        d,
        eps,
        ur: oblique(slip),
        rho_f: RHO,
        nu: NU,
    }
}

fn k_from_cd(cd: f64, d: f64, slip: f64) -> f64 {
    0.125 * cd * RHO * PI * d * d * slip
}

const MODELS: [ModelType; 2] = [ModelType::A, ModelType::B];

#[test]
fn hoelzer_sommerfeld_matches_published_formula() {
    let rows = table("clumps", "hoelzer_sommerfeld.csv");
    assert_eq!(rows.len(), 5 * 41);
    let d_v = 3e-3;
    let hs = per_clump("HoelzerSommerfeldDrag", ModelType::A, &[]);
    for r in rows {
        let (shape, re, cd) = ((r[0], r[1], r[2]), r[3], r[4]);
        let c = HoelzerSommerfeld::cd(shape.0, shape.1, shape.2, re);
        assert!(rel(c, cd) < 1e-12, "{shape:?} Re {re}: {c} vs {cd}");
        let slip = re * NU / d_v;
        let k = hs.coefficient(&clump(d_v, shape, 1.0, slip));
        assert!(
            rel(k, k_from_cd(cd, d_v, slip)) < 1e-12,
            "K {shape:?} Re {re}"
        );
    }
}

#[test]
fn hoelzer_sommerfeld_of_a_sphere_is_the_published_limit() {
    for i in 0..=40 {
        let re = 10f64.powf(-3.0 + 0.2 * i as f64);
        let by_hand = 24.0 / re + 3.0 / re.sqrt() + 0.42;
        assert!(
            rel(HoelzerSommerfeld::cd(1.0, 1.0, 1.0, re), by_hand) < 1e-14,
            "Re {re}"
        );
    }
    // The Newton term with log10 (not ln) at the cube's sphericity, by hand: 0.42 10^(0.4 x^0.2).
    let x: f64 = -(0.806f64.log10());
    let newton = 0.42 * 10f64.powf(0.4 * x.powf(0.2));
    let big = 1e12; // the other terms vanish as Re -> inf
    assert!(rel(HoelzerSommerfeld::cd(0.806, 1.0, 1.0, big), newton) < 1e-5);
    // 0.745 with log10; ln would give 0.827.
    assert!((newton - 0.745).abs() < 1e-3, "{newton}");
}

#[test]
fn per_clump_laws_on_a_one_sphere_clump_are_the_sphere_laws() {
    // A clump of one sphere: sphericity, phi_perp, phi_par = 1, d_v = d.
    let d = 1e-3;
    let sphere = (1.0, 1.0, 1.0);
    for model in MODELS {
        let hl = drag::HaiderLevenspiel::new(model, 1.0);
        let ga = drag::Ganser::new(model, 1.0, 1.0);
        let hl_clump = per_clump("HaiderLevenspielClumpDrag", model, &[]);
        let ga_clump = per_clump("GanserClumpDrag", model, &[]);
        let ga_iso = per_clump("GanserClumpDrag", model, &[("dn", "isometric")]);
        let hs = per_clump("HoelzerSommerfeldDrag", model, &[]);
        for eps in [1.0, 0.7, 0.45] {
            for i in 0..=30 {
                let re = 10f64.powf(-3.0 + 0.25 * i as f64);
                let slip = re * NU / d;
                let (c, s) = (clump(d, sphere, eps, slip), sphere_input(d, eps, slip));
                assert_eq!(hl_clump.coefficient(&c), hl.coefficient(&s), "HL Re {re}");
                assert_eq!(
                    ga_clump.coefficient(&c),
                    ga.coefficient(&s),
                    "Ganser Re {re}"
                );
                assert_eq!(
                    ga_iso.coefficient(&c),
                    ga.coefficient(&s),
                    "Ganser iso Re {re}"
                );
                let hand = k_from_cd(24.0 / re + 3.0 / re.sqrt() + 0.42, d, slip);
                assert!(
                    rel(hs.coefficient(&c), model.from_model_a(hand, eps)) < 1e-12,
                    "HS Re {re}"
                );
            }
        }
    }
}

#[test]
fn shape_laws_take_the_clumps_geometry() {
    // Haider-Levenspiel: the clump's sphericity (table of drag/ from the published formula).
    let d_v = 2e-3;
    let hl = per_clump("HaiderLevenspielClumpDrag", ModelType::A, &[]);
    for r in table("drag", "haider_levenspiel.csv") {
        let (psi, re, cd) = (r[0], r[1], r[2]);
        let slip = re * NU / d_v;
        // phi_perp and phi_par are not read: nonsense values must not matter.
        let k = hl.coefficient(&clump(d_v, (psi, 0.0, 0.0), 1.0, slip));
        assert!(
            rel(k, k_from_cd(cd, d_v, slip)) < 1e-12,
            "HL psi {psi} Re {re}"
        );
    }
    // Ganser: dn / d_v = 1 / sqrt(phi_perp) for the slip direction (table of drag/, which
    // varies dn_over_ds at fixed psi).
    let ga = per_clump("GanserClumpDrag", ModelType::A, &[]);
    let iso = per_clump("GanserClumpDrag", ModelType::A, &[("dn", "isometric")]);
    for r in table("drag", "ganser.csv") {
        let (psi, dn, re, cd) = (r[0], r[1], r[2], r[3]);
        let slip = re * NU / d_v;
        let phi_perp = 1.0 / (dn * dn);
        let k = ga.coefficient(&clump(d_v, (psi, phi_perp, 0.0), 1.0, slip));
        assert!(
            rel(k, k_from_cd(cd, d_v, slip)) < 1e-12,
            "Ganser psi {psi} dn {dn} Re {re}"
        );
        if dn == 1.0 {
            let k = iso.coefficient(&clump(d_v, (psi, 0.37, 0.0), 1.0, slip));
            assert!(
                rel(k, k_from_cd(cd, d_v, slip)) < 1e-12,
                "isometric psi {psi} Re {re}"
            );
        }
    }
}

#[test]
fn needs_say_what_each_law_reads() {
    let dir = |w: &str, p: &[(&str, &str)]| build(w, ModelType::B, p).needs();
    let directional = ShapeNeeds {
        directional: true,
        shading: false,
        neighbours: false,
    };
    assert_eq!(dir("HoelzerSommerfeldDrag", &[]), directional);
    assert_eq!(dir("GanserClumpDrag", &[]), directional);
    assert_eq!(
        dir("GanserClumpDrag", &[("dn", "isometric")]),
        ShapeNeeds::default()
    );
    assert_eq!(dir("HaiderLevenspielClumpDrag", &[]), ShapeNeeds::default());
    let shading = ShapeNeeds {
        directional: false,
        shading: true,
        neighbours: false,
    };
    assert_eq!(
        dir("MultiSphereDrag", &[("coefficients", "unity")]),
        ShapeNeeds::default()
    );
    assert_eq!(
        dir("MultiSphereDrag", &[("coefficients", "placeholder")]),
        shading
    );
    assert_eq!(
        dir("MultiSphereDrag", &[("coefficients", "w_test.toml")]),
        shading
    );
    assert_eq!(
        dir("SphereLawDrag", &[("law", "DiFelice")]),
        ShapeNeeds::default()
    );
}

#[test]
fn di_felice_correction_of_a_clump_law_matches_the_published_form() {
    let rows = table("clumps", "clump_voidage.csv");
    assert_eq!(rows.len(), 5 * 4 * 21);
    let plain = per_clump("HoelzerSommerfeldDrag", ModelType::A, &[]);
    let df: Vec<_> = MODELS
        .iter()
        .map(|&m| per_clump("HoelzerSommerfeldDrag", m, &[("voidage", "DiFelice")]))
        .collect();
    for r in rows {
        let (shape, d_v, eps, slip) = ((r[0], r[1], r[2]), r[3], r[4], r[5]);
        let c = clump(d_v, shape, eps, slip);
        assert!(
            rel(plain.coefficient(&c), r[6]) < 1e-12,
            "none {shape:?} eps {eps} slip {slip}"
        );
        assert!(
            rel(df[0].coefficient(&c), r[7]) < 1e-12,
            "A {shape:?} eps {eps} slip {slip}"
        );
        assert!(
            rel(df[1].coefficient(&c), r[8]) < 1e-12,
            "B {shape:?} eps {eps} slip {slip}"
        );
    }
}

#[test]
fn zero_slip_gives_a_finite_stokes_like_k_for_per_clump_laws() {
    let d_v = 1e-3;
    let mu = RHO * NU;
    for word in [
        "HoelzerSommerfeldDrag",
        "GanserClumpDrag",
        "HaiderLevenspielClumpDrag",
    ] {
        for voidage in ["none", "DiFelice"] {
            for model in MODELS {
                let law = per_clump(word, model, &[("voidage", voidage)]);
                for shape in [(1.0, 1.0, 1.0), (0.8, 1.2, 0.6), (0.6, 0.5, 0.9)] {
                    for eps in [1.0, 0.5] {
                        let k0 = law.coefficient(&clump(d_v, shape, eps, 0.0));
                        let kt = law.coefficient(&clump(d_v, shape, eps, 1e-14));
                        assert!(k0.is_finite() && k0 > 0.0, "{word} {voidage}: {k0}");
                        assert!(
                            rel(k0, kt) < 1e-5,
                            "{word} {voidage}: K(0) {k0} vs K(tiny) {kt}"
                        );
                    }
                }
            }
        }
    }
    // By hand for a sphere at rest: HS Cd Re -> 8 + 16 = 24, K = 3 pi mu d.
    let hs = per_clump("HoelzerSommerfeldDrag", ModelType::A, &[]);
    let k0 = hs.coefficient(&clump(d_v, (1.0, 1.0, 1.0), 1.0, 0.0));
    assert!(rel(k0, 3.0 * PI * mu * d_v) < 1e-14);
}

#[test]
fn model_b_divides_by_the_clumps_eps() {
    for word in [
        "HoelzerSommerfeldDrag",
        "GanserClumpDrag",
        "HaiderLevenspielClumpDrag",
    ] {
        let (a, b) = (
            per_clump(word, ModelType::A, &[]),
            per_clump(word, ModelType::B, &[]),
        );
        let c = clump(2e-3, (0.8, 0.9, 0.7), 0.55, 0.03);
        assert!(
            rel(b.coefficient(&c), a.coefficient(&c) / 0.55) < 1e-15,
            "{word}"
        );
    }
}

#[test]
fn registry_errors_are_explicit() {
    let dir = Path::new("/nonexistent");
    let e = by_name("StokesClumpDrag", ModelType::B, &LawParams::new(), dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("StokesClumpDrag") && e.contains("MultiSphereDrag"),
        "{e}"
    );
    for w in words() {
        assert!(e.contains(w), "{e} lacks {w}");
    }
    let e = by_name(
        "HoelzerSommerfeldDrag",
        ModelType::B,
        &params(&[("voidag", "none")]),
        dir,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("voidag") && e.contains("voidage"), "{e}");
    let e = by_name(
        "GanserClumpDrag",
        ModelType::B,
        &params(&[("voidage", "Ergun")]),
        dir,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("voidage") && e.contains("Ergun") && e.contains("DiFelice"),
        "{e}"
    );
    let e = by_name(
        "GanserClumpDrag",
        ModelType::B,
        &params(&[("dn", "volume")]),
        dir,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("'dn'") && e.contains("projected") && e.contains("isometric"),
        "{e}"
    );
    let mut p = LawParams::new();
    p.insert("voidage".into(), ParamValue::Bool(true));
    assert!(matches!(
        by_name("HaiderLevenspielClumpDrag", ModelType::B, &p, dir),
        Err(ClumpDragError::Param(drag::DragError::BadParam { .. }))
    ));
    // Names and summaries.
    for w in words() {
        let p = match w {
            "MultiSphereDrag" => params(&[("coefficients", "unity")]),
            "SphereLawDrag" => params(&[("law", "Clift")]),
            _ => LawParams::new(),
        };
        let l = by_name(w, ModelType::A, &p, dir).unwrap();
        assert_eq!(l.name(), w);
        assert!(l.summary().starts_with(w), "{}", l.summary());
    }
}

/// K means what it means for the sphere laws: |F| = K |ur| with F = Cd rho/2 |ur|^2 pi/4 d_v^2.
#[test]
fn per_clump_force_is_k_times_slip_along_the_slip() {
    let law = per_clump("HoelzerSommerfeldDrag", ModelType::A, &[]);
    let c = clump(2e-3, (0.8, 0.9, 0.7), 1.0, 0.05);
    let k = law.coefficient(&c);
    let re = 2e-3 * 0.05 / NU;
    let f = HoelzerSommerfeld::cd(0.8, 0.9, 0.7, re) * RHO / 2.0 * PI / 4.0 * 4e-6 * 0.05 * 0.05;
    assert!(rel(k * norm(c.ur), f) < 1e-12);
}
