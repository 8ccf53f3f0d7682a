// SPDX-License-Identifier: GPL-3.0-or-later
//! Tests of the per-sphere laws (MultiSphereDrag, SphereLawDrag), the shading factor W and its
//! coefficient files. References: tables of tests/fixtures/clumps/make_tables.py (W and the
//! published multi-sphere force evaluated in Python with `fluids`' Morrison and Clift), the
//! sphere laws of `crate::drag`, and limits by hand. 1e-12 tolerances are rounding (the same
//! formula in a different evaluation order); `assert_eq!` where the arithmetic is the same.
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use super::tests::{build, clump, fixtures, oblique, params, rel, sphere_input, table, NU, RHO};
use super::*;
use crate::drag::{self, DragLaw, ParamValue};

const MODELS: [ModelType; 2] = [ModelType::A, ModelType::B];

fn per_sphere(word: &str, model: ModelType, p: &[(&str, &str)]) -> Box<dyn PerSphereLaw> {
    match build(word, model, p) {
        ClumpDrag::PerSphere(l) => l,
        ClumpDrag::PerClump(l) => panic!("{} is per clump", l.name()),
    }
}

fn test_set() -> ShadingCoefficients {
    ShadingCoefficients::from_file(&fixtures().join("clumps/w_test.toml")).unwrap()
}

fn sphere(d: f64, eps: f64, slip: f64, shading: (f64, f64, f64, f64)) -> SphereFlow {
    SphereFlow {
        d,
        a_sh: shading.0,
        a_bs: shading.1,
        a_f: shading.2,
        s: shading.3,
        n_perp: 0.0,
        n_par: 0.0,
        eps,
        ur: oblique(slip),
    }
}

/// A clump whose own data differ from its spheres': per-sphere laws must read only rho_f, nu.
fn decoy_clump() -> ClumpFlow {
    clump(7e-3, (0.5, 0.3, 0.2), 0.33, 0.9)
}

fn k_one(law: &dyn PerSphereLaw, s: SphereFlow) -> f64 {
    let mut k = [f64::NAN];
    law.coefficients(&decoy_clump(), &[s], &mut k);
    k[0]
}

const LONE: (f64, f64, f64, f64) = (0.0, 0.0, 1.0, 0.0);

#[test]
fn shading_factor_matches_published_formula() {
    let set = test_set();
    assert_eq!(set.get('Q'), 3.0);
    assert_eq!(set.get('H'), -0.4);
    assert!(set.get('W').is_nan());
    assert!(set.provenance.contains("not a fit"));
    let w = ShadingFactor::new(set);
    let rows = table("clumps", "shading_factor.csv");
    assert_eq!(rows.len(), 16 * 6);
    for r in rows {
        let v = w.eval(r[0], r[1], r[2], r[3], r[4]);
        assert!(rel(v, r[5]) < 1e-12, "{r:?}: {v}");
    }
    // Rounding just outside the ranges is clamped, not NaN.
    assert!(w
        .eval(10.0, -1e-17, -1e-17, 1.0 + 1e-16, -1e-17)
        .is_finite());
}

#[test]
fn multi_sphere_matches_published_force() {
    let rows = table("clumps", "multi_sphere.csv");
    assert_eq!(rows.len(), 2 * 2 * 4 * 25 * 6);
    let curves = [SphereCurve::Morrison, SphereCurve::Clift];
    let voidages = [Voidage::None, Voidage::DiFelice];
    for r in rows {
        let (curve, voidage) = (curves[r[0] as usize], voidages[r[1] as usize]);
        let (d, eps, slip) = (r[2], r[3], r[4]);
        let s = sphere(d, eps, slip, (r[5], r[6], r[7], r[8]));
        for (model, want) in [(ModelType::A, r[9]), (ModelType::B, r[10])] {
            let law = MultiSphere::new(model, voidage, curve, test_set());
            let k = k_one(&law, s);
            assert!(rel(k, want) < 1e-12, "{r:?} {model:?}: {k} vs {want}");
        }
    }
}

#[test]
fn a_batch_of_spheres_is_each_sphere_on_its_own() {
    let law = per_sphere(
        "MultiSphereDrag",
        ModelType::B,
        &[("coefficients", "w_test.toml")],
    );
    let spheres: Vec<SphereFlow> = (0..12)
        .map(|i| {
            let x = i as f64 / 11.0;
            sphere(
                1e-3 * (1.0 + x),
                0.4 + 0.5 * x,
                0.01 + 0.2 * x,
                (x, 1.0 - x, 0.6 + 0.4 * x, 3.0 * x),
            )
        })
        .collect();
    let mut out = vec![f64::NAN; 12];
    law.coefficients(&decoy_clump(), &spheres, &mut out);
    for (s, k) in spheres.iter().zip(&out) {
        assert_eq!(*k, k_one(law.as_ref(), *s));
        assert!(*k > 0.0);
    }
    // Different spheres, different K: the loop does not reuse one sphere's values.
    assert!(out.windows(2).all(|w| w[0] != w[1]));
}

#[test]
fn unity_is_the_sphere_curve_exactly() {
    let d = 1.5e-3;
    for model in MODELS {
        for (curve, sphere_law) in [
            (
                "Morrison",
                drag::by_name("Morrison", model, &LawParams::new()).unwrap(),
            ),
            (
                "Clift",
                drag::by_name("Clift", model, &LawParams::new()).unwrap(),
            ),
        ] {
            let law = per_sphere(
                "MultiSphereDrag",
                model,
                &[("coefficients", "unity"), ("sphere_curve", curve)],
            );
            for eps in [1.0, 0.6] {
                for i in 0..=36 {
                    let re = 10f64.powf(-3.05 + 0.25 * i as f64);
                    let slip = re * NU / d;
                    // Any shading: unity ignores it.
                    let s = sphere(d, eps, slip, (0.7, 0.3, 0.8, 1.5));
                    assert_eq!(
                        k_one(law.as_ref(), s),
                        sphere_law.coefficient(&sphere_input(d, eps, slip)),
                        "{curve} {model:?} eps {eps} Re {re}"
                    );
                }
            }
        }
    }
}

#[test]
fn di_felice_voidage_on_one_sphere_is_drag_di_felice() {
    let d = 5e-4;
    for model in MODELS {
        let reference = drag::by_name("DiFelice", model, &LawParams::new()).unwrap();
        let ms = per_sphere(
            "MultiSphereDrag",
            model,
            &[
                ("coefficients", "unity"),
                ("sphere_curve", "DallaValle"),
                ("voidage", "DiFelice"),
            ],
        );
        let sl = per_sphere("SphereLawDrag", model, &[("law", "DiFeliceDrag")]);
        for eps in [0.35, 0.45, 0.6, 0.8, 0.95, 1.0] {
            for i in 0..=40 {
                let re = 10f64.powf(-3.0 + 0.2 * i as f64);
                let slip = re * NU / (d * eps);
                let want = reference.coefficient(&sphere_input(d, eps, slip));
                let k = k_one(ms.as_ref(), sphere(d, eps, slip, LONE));
                assert!(
                    rel(k, want) < 1e-12,
                    "{model:?} eps {eps} Re {re}: {k} vs {want}"
                );
                assert_eq!(k_one(sl.as_ref(), sphere(d, eps, slip, LONE)), want);
            }
        }
    }
}

#[test]
fn placeholder_keeps_a_lone_sphere_and_shades_a_trailing_one() {
    let d = 1e-3;
    let law = per_sphere(
        "MultiSphereDrag",
        ModelType::A,
        &[("coefficients", "placeholder")],
    );
    let morrison = drag::Morrison {
        model: ModelType::A,
    };
    for i in 0..=28 {
        let re = 10f64.powf(-3.0 + 0.25 * i as f64);
        let slip = re * NU / d;
        let alone = morrison.coefficient(&sphere_input(d, 1.0, slip));
        assert_eq!(
            k_one(law.as_ref(), sphere(d, 1.0, slip, LONE)),
            alone,
            "Re {re}"
        );
        // Two touching spheres in line, by hand: W = 1 - 0.6 a_sh - 0.1 a_bs.
        let leading = k_one(law.as_ref(), sphere(d, 1.0, slip, (0.0, 1.0, 1.0, 0.0)));
        let trailing = k_one(law.as_ref(), sphere(d, 1.0, slip, (1.0, 0.0, 1.0, 1.0)));
        assert!(rel(leading, 0.9 * alone) < 1e-15 && rel(trailing, 0.4 * alone) < 1e-15);
    }
    let set = ShadingCoefficients::placeholder();
    assert!(
        set.provenance.contains("not a calibration"),
        "{}",
        set.provenance
    );
}

#[test]
fn negative_w_is_clamped_to_zero_and_counted() {
    let set = ShadingCoefficients::from_pairs(&[('A', 1.0), ('B', 1.5)], "test", "test").unwrap();
    let law = MultiSphere::new(ModelType::B, Voidage::None, SphereCurve::Clift, set);
    let spheres = [
        sphere(1e-3, 0.5, 0.1, LONE),                 // W = 1
        sphere(1e-3, 0.5, 0.1, (1.0, 0.0, 1.0, 1.0)), // W = -0.5
        sphere(1e-3, 0.5, 0.1, (0.9, 0.0, 1.0, 1.0)), // W = -0.35
    ];
    let mut k = [f64::NAN; 3];
    law.coefficients(&decoy_clump(), &spheres, &mut k);
    assert!(k[0] > 0.0);
    assert_eq!(&k[1..], &[0.0, 0.0]);
    assert_eq!(law.clamped_weights(), 2);
    law.coefficients(&decoy_clump(), &spheres, &mut k);
    assert_eq!(law.clamped_weights(), 4);
    let ok = MultiSphere::new(ModelType::B, Voidage::None, SphereCurve::Clift, test_set());
    ok.coefficients(&decoy_clump(), &spheres, &mut k);
    assert_eq!(ok.clamped_weights(), 0);
}

#[test]
fn zero_slip_gives_a_finite_k_for_per_sphere_laws() {
    let d = 1e-3;
    let mu = RHO * NU;
    let laws: [(&str, &[(&str, &str)]); 5] = [
        (
            "MultiSphereDrag",
            &[("coefficients", "unity"), ("sphere_curve", "Morrison")],
        ),
        (
            "MultiSphereDrag",
            &[("coefficients", "placeholder"), ("sphere_curve", "Clift")],
        ),
        (
            "MultiSphereDrag",
            &[
                ("coefficients", "w_test.toml"),
                ("sphere_curve", "DallaValle"),
            ],
        ),
        ("SphereLawDrag", &[("law", "SchillerNaumann")]),
        ("SphereLawDrag", &[("law", "Beetstra")]),
    ];
    for (word, p) in laws {
        for voidage in ["none", "DiFelice"] {
            for model in MODELS {
                let mut p = p.to_vec();
                p.push(("voidage", voidage));
                let law = per_sphere(word, model, &p);
                for shading in [LONE, (1.0, 1.0, 0.9, 1.0), (0.4, 0.2, 0.8, 2.0)] {
                    for eps in [1.0, 0.45] {
                        let k0 = k_one(law.as_ref(), sphere(d, eps, 0.0, shading));
                        let kt = k_one(law.as_ref(), sphere(d, eps, 1e-14, shading));
                        assert!(k0.is_finite() && k0 > 0.0, "{word} {p:?}: {k0}");
                        // 1e-2, not tighter: w_test's W has a Re^0.25 term, 5.6e-3 at the
                        // Re = 1e-11 of the tiny slip (the other laws agree to ~1e-5).
                        assert!(
                            rel(k0, kt) < 1e-2,
                            "{word} {p:?}: K(0) {k0} vs K(tiny) {kt}"
                        );
                    }
                }
            }
        }
    }
    // By hand: a lone sphere at rest under unity is Stokes, 3 pi mu d.
    let law = per_sphere(
        "MultiSphereDrag",
        ModelType::A,
        &[("coefficients", "unity")],
    );
    assert!(
        rel(
            k_one(law.as_ref(), sphere(d, 1.0, 0.0, LONE)),
            3.0 * PI * mu * d
        ) < 1e-15
    );
}

#[test]
fn sphere_law_hands_its_parameters_to_the_sphere_law() {
    let mut p = params(&[("law", "Ganser")]);
    p.insert("sphericity".into(), ParamValue::Number(0.8));
    let dir = fixtures().join("clumps");
    let ClumpDrag::PerSphere(law) = by_name("SphereLawDrag", ModelType::B, &p, &dir).unwrap()
    else {
        panic!("per sphere")
    };
    let ganser = drag::Ganser::new(ModelType::B, 0.8, 1.0);
    let s = sphere(2e-3, 0.6, 0.05, LONE);
    assert_eq!(
        k_one(law.as_ref(), s),
        ganser.coefficient(&sphere_input(2e-3, 0.6, 0.05))
    );
    p.insert("sphericty".into(), ParamValue::Number(0.8));
    let e = by_name("SphereLawDrag", ModelType::B, &p, &dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sphericty") && e.contains("Ganser"), "{e}");
    let e = by_name("SphereLawDrag", ModelType::B, &LawParams::new(), &dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'law'") && e.contains("DiFelice"), "{e}");
    let e = by_name(
        "SphereLawDrag",
        ModelType::B,
        &params(&[("law", "Stokes")]),
        &dir,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("Stokes") && e.contains("SchillerNaumann"), "{e}");
}

/// A scratch directory of this test process.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tandem-clumpdrag-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The test set's file with one line replaced (or removed when `with` is empty).
fn edited_set(dir: &Path, name: &str, line_start: &str, with: &str) -> PathBuf {
    let text = std::fs::read_to_string(fixtures().join("clumps/w_test.toml")).unwrap();
    let mut found = false;
    let lines: Vec<String> = text
        .lines()
        .filter_map(|l| {
            if l.starts_with(line_start) {
                found = true;
                (!with.is_empty()).then(|| with.to_string())
            } else {
                Some(l.to_string())
            }
        })
        .collect();
    assert!(found, "{line_start}");
    let p = dir.join(name);
    std::fs::write(&p, lines.join("\n")).unwrap();
    p
}

#[test]
fn coefficient_files_are_checked_with_file_and_letter_named() {
    let dir = scratch("files");
    let build_with = |file: &str| {
        by_name(
            "MultiSphereDrag",
            ModelType::B,
            &params(&[("coefficients", file)]),
            &dir,
        )
    };
    let cases = [
        ("missing.toml", "Q = ", "", "'Q'", "missing"),
        ("c_zero.toml", "C = ", "C = 0", "'C'", "> 0"),
        ("y_negative.toml", "Y = ", "Y = -1.0", "'Y'", "> 0"),
        ("d_negative.toml", "D = ", "D = -0.5", "'D'", ">= 0"),
        ("not_number.toml", "E = ", "E = \"0.2\"", "'E'", "number"),
        (
            "w_letter.toml",
            "V = ",
            "V = 1.0\nW = 1.0",
            "'W'",
            "unknown key",
        ),
        (
            "no_provenance.toml",
            "provenance",
            "",
            "provenance",
            "missing",
        ),
        (
            "empty_provenance.toml",
            "provenance",
            "provenance = \" \"",
            "provenance",
            "non-empty",
        ),
        ("syntax.toml", "A = ", "A = = 1", "syntax.toml", "A"),
        ("range_reversed.toml", "A = ", "A = 1.0\nre_range = [300.0, 0.1]", "re_range", "low <= high"),
        ("range_one.toml", "A = ", "A = 1.0\nre_range = [300.0]", "re_range", "two numbers"),
        ("range_text.toml", "A = ", "A = 1.0\nre_range = \"0.1-300\"", "re_range", "two numbers"),
    ];
    for (name, line, with, letter, what) in cases {
        let path = edited_set(&dir, name, line, with);
        let e = build_with(name).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains(&path.display().to_string()) && msg.contains(letter) && msg.contains(what),
            "{name}: {msg}"
        );
        assert!(
            matches!(
                e,
                ClumpDragError::Coefficient { .. } | ClumpDragError::CoefficientFile { .. }
            ),
            "{name}: {e:?}"
        );
    }
    // Integers are numbers; an absolute path ignores base_dir.
    let ints = edited_set(&dir, "ints.toml", "A = ", "A = 1");
    let abs = ints.display().to_string();
    let l = by_name(
        "MultiSphereDrag",
        ModelType::B,
        &params(&[("coefficients", &abs)]),
        Path::new("/x"),
    );
    let l = l.unwrap();
    assert!(l.summary().contains(&abs));
    // No re_range in the file: the law knows no fitted range; with one, it says it and where.
    assert_eq!(l.fitted_range(), None);
    edited_set(&dir, "ranged.toml", "A = ", "A = 1\nre_range = [0.1, 300]");
    let l = by_name("MultiSphereDrag", ModelType::B, &params(&[("coefficients", "ranged.toml")]), &dir).unwrap();
    let (range, source) = l.fitted_range().unwrap();
    assert_eq!(range, (0.1, 300.0));
    assert!(source.contains("ranged.toml"), "{source}");
    // A relative path is taken from base_dir, and a missing file names the path it tried.
    let e = build_with("w_test.toml").unwrap_err();
    assert!(matches!(e, ClumpDragError::CoefficientRead { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains(&dir.join("w_test.toml").display().to_string()),
        "{e}"
    );
    // Required.
    let e = by_name("MultiSphereDrag", ModelType::B, &LawParams::new(), &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'coefficients'") && e.contains("unity") && e.contains("placeholder"),
        "{e}"
    );
    let bad_curve = params(&[("coefficients", "unity"), ("sphere_curve", "Stokes")]);
    let e = by_name("MultiSphereDrag", ModelType::B, &bad_curve, &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sphere_curve") && e.contains("Clift") && e.contains("Morrison"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn summary_names_the_coefficients_and_their_provenance() {
    let law = per_sphere(
        "MultiSphereDrag",
        ModelType::B,
        &[
            ("coefficients", "placeholder"),
            ("sphere_curve", "Clift"),
            ("voidage", "DiFelice"),
        ],
    );
    let s = law.summary();
    assert!(
        s.contains("placeholder")
            && s.contains("not a calibration")
            && s.contains("Clift")
            && s.contains("DiFelice"),
        "{s}"
    );
}

#[test]
fn a_neighbour_file_multiplies_w_by_its_factor_and_asks_for_the_sums() {
    let dir = scratch("neighbour");
    let with_factor = "V = 1.0\nk_n = 0.375\nkappa_n = 2\nre_n = 7.0\ngamma_n = 1.4";
    edited_set(&dir, "n.toml", "V = ", with_factor);
    let build_with = |file: &str| by_name("MultiSphereDrag", ModelType::A, &params(&[("coefficients", file), ("sphere_curve", "Clift")]), &dir);
    let law = match build_with("n.toml").unwrap() {
        ClumpDrag::PerSphere(l) => l,
        ClumpDrag::PerClump(_) => unreachable!(),
    };
    assert!(law.needs().neighbours && law.needs().shading);
    let seed = MultiSphere::new(ModelType::A, Voidage::None, SphereCurve::Clift, test_set());
    assert!(!seed.needs().neighbours);
    // The same sphere with and without neighbours: the ratio of the drags is L of the module
    // doc, evaluated here at the sphere's own Re.
    let shading = (0.3, 0.2, 0.9, 1.0);
    let (d, slip) = (1e-3, 0.05);
    let alone = sphere(d, 1.0, slip, shading);
    let crowded = SphereFlow { n_perp: 1.5, n_par: 0.5, ..alone };
    let re = d * slip / NU;
    let l = 1.0 / (1.0 + 0.375 * (1.5 + 2.0 * 0.5) / (1.0 + (re / 7.0).powf(1.4)));
    assert!(rel(k_one(&*law, crowded) / k_one(&*law, alone), l) < 1e-12);
    // Without neighbours it is the seed's W of the same letters.
    assert!(rel(k_one(&*law, alone), k_one(&seed, alone)) < 1e-12);
    // Part of the factor, or out of its range, is refused naming the file and the key.
    edited_set(&dir, "part.toml", "V = ", "V = 1.0\nk_n = 0.4\nre_n = 7.0");
    let e = build_with("part.toml").unwrap_err().to_string();
    assert!(e.contains("part.toml") && e.contains("missing kappa_n, gamma_n"), "{e}");
    edited_set(&dir, "neg.toml", "V = ", "V = 1.0\nk_n = -0.4\nkappa_n = 2\nre_n = 7.0\ngamma_n = 1.4");
    let e = build_with("neg.toml").unwrap_err().to_string();
    assert!(e.contains("neg.toml") && e.contains("'k_n'") && e.contains(">= 0"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
