// SPDX-License-Identifier: GPL-3.0-or-later
//! Clump drag laws alone (issue 7, "Speed"): the drag part of a coupling step with 10,000
//! clumps of 12 spheres, through the public API the coupling stage calls
//! (`clumps::drag::by_name`, `PerSphereLaw::coefficients`, `PerClumpLaw::coefficient`).
//!
//! - `per_sphere/<law>`: one `coefficients` call per clump on its 12 spheres (120,000 spheres);
//! - `per_clump/<law>`: one `coefficient` call per clump (10,000 clumps);
//! - `per_sphere/w_test-Morrison-given-ShapeTerms`: the same law's arithmetic written out, with
//!   W's Re-independent terms precomputed (what a shading table could hand over instead);
//! - `sphere_path/<law>`: the sphere laws of `drag::` on 120,000 lone spheres, the cost the
//!   per-sphere clump laws add to.
//!
//! Inputs are deterministic pseudo-random (splitmix64): water, spheres of 1-3 mm, slips giving
//! Re ~ 1-1000, eps 0.4-1, shading fractions spread over [0, 1]; so every branch of the curves
//! is visited in a data-dependent order, as in a run.
//!
//! Run single-threaded and short (2-core machine shared with other jobs):
//!   cargo bench -p tandem --bench clump_drag -- --warm-up-time 1 --measurement-time 3
//! Samples are this thread's CPU time (CLOCK_THREAD_CPUTIME_ID: a preempted thread does not
//! count the time it was off the core), unless TANDEM_BENCH_WALL=1. A table of ns per sphere or
//! per clump and ms per 10,000 clumps is printed at the end.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::f64::consts::PI;

use tandem::clumps::drag::{by_name, ClumpDrag, ClumpFlow, SphereFlow};
use tandem::clumps::drag::{ShadingCoefficients, ShadingFactor, ShapeTerms, SphereCurve};
use tandem::drag::{self, DragInput, LawParams, ModelType, ParamValue};

const CLUMPS: usize = 10_000;
const PER_CLUMP: usize = 12;
const RHO: f64 = 998.0;
const NU: f64 = 1e-6;

/// Samples: thread CPU time by default, wall time with TANDEM_BENCH_WALL=1.
fn now(wall: bool) -> Duration {
    if wall {
        static T0: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
        return T0.get_or_init(Instant::now).elapsed();
    }
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the valid pointer it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

struct Rng(u64);
impl Rng {
    /// splitmix64, mapped to [0, 1).
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn slip(&mut self, magnitude: f64) -> [f64; 3] {
        let v = [
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
        ];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-3);
        v.map(|x| x / n * magnitude)
    }
}

struct Scene {
    clumps: Vec<ClumpFlow>,
    /// Clump i's spheres are spheres[12 i .. 12 i + 12].
    spheres: Vec<SphereFlow>,
}

fn scene() -> Scene {
    let mut r = Rng(0x5EED);
    let mut clumps = Vec::with_capacity(CLUMPS);
    let mut spheres = Vec::with_capacity(CLUMPS * PER_CLUMP);
    for _ in 0..CLUMPS {
        let d = r.range(1e-3, 3e-3);
        let eps = r.range(0.4, 1.0);
        // Slip 0.5e-3 .. 0.5 m/s: Re of a sphere ~ 0.5 .. 1500.
        let slip = 10f64.powf(r.range(-3.3, -0.3));
        let ur = r.slip(slip);
        clumps.push(ClumpFlow {
            d_v: d * (PER_CLUMP as f64).cbrt(),
            sphericity: r.range(0.6, 0.95),
            phi_perp: r.range(0.5, 1.6),
            phi_par: r.range(0.5, 1.2),
            eps,
            ur,
            rho_f: RHO,
            nu: NU,
        });
        for k in 0..PER_CLUMP {
            // Spheres of one clump: slightly different slips (rotation) and cells.
            let jitter = r.slip(0.1 * slip);
            spheres.push(SphereFlow {
                d,
                a_sh: if k == 0 { 0.0 } else { r.next() },
                a_bs: if k == PER_CLUMP - 1 { 0.0 } else { r.next() },
                a_f: r.range(0.7, 1.0),
                s: k as f64 * 0.5,
                n_perp: 0.0,
                n_par: 0.0,
                eps: (eps + r.range(-0.05, 0.05)).clamp(0.35, 1.0),
                ur: [ur[0] + jitter[0], ur[1] + jitter[1], ur[2] + jitter[2]],
            });
        }
    }
    Scene { clumps, spheres }
}

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/clumps")
}

fn law(word: &str, p: &[(&str, &str)]) -> ClumpDrag {
    let params: LawParams = p
        .iter()
        .map(|(k, v)| (k.to_string(), ParamValue::Text(v.to_string())))
        .collect();
    by_name(word, ModelType::B, &params, &fixtures()).expect("bench law")
}

fn bench(c: &mut Criterion) {
    let wall = std::env::var_os("TANDEM_BENCH_WALL").is_some_and(|v| v != "0");
    let sc = scene();
    let mut report: Vec<(String, f64, usize, &str)> = Vec::new();
    let mut timed = |c: &mut Criterion,
                     group: &str,
                     name: &str,
                     n: usize,
                     unit: &'static str,
                     f: &mut dyn FnMut()| {
        let mut total = (Duration::ZERO, 0u64);
        let mut g = c.benchmark_group(group);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let t0 = now(wall);
                for _ in 0..iters {
                    f();
                }
                let dt = now(wall) - t0;
                total.0 += dt;
                total.1 += iters;
                dt
            })
        });
        g.finish();
        if total.1 > 0 {
            let ns = total.0.as_secs_f64() * 1e9 / total.1 as f64;
            report.push((format!("{group}/{name}"), ns, n, unit));
        }
    };

    let per_sphere: [(&str, ClumpDrag); 6] = [
        (
            "unity-Morrison",
            law("MultiSphereDrag", &[("coefficients", "unity")]),
        ),
        (
            "placeholder-Morrison",
            law("MultiSphereDrag", &[("coefficients", "placeholder")]),
        ),
        (
            "placeholder-Clift",
            law(
                "MultiSphereDrag",
                &[("coefficients", "placeholder"), ("sphere_curve", "Clift")],
            ),
        ),
        (
            "w_test-Morrison",
            law("MultiSphereDrag", &[("coefficients", "w_test.toml")]),
        ),
        (
            "placeholder-Morrison-DiFelice",
            law(
                "MultiSphereDrag",
                &[("coefficients", "placeholder"), ("voidage", "DiFelice")],
            ),
        ),
        (
            "SphereLaw-DiFelice",
            law("SphereLawDrag", &[("law", "DiFelice")]),
        ),
    ];
    let mut out = vec![0.0; sc.spheres.len()];
    for (name, l) in &per_sphere {
        let ClumpDrag::PerSphere(l) = l else {
            unreachable!()
        };
        timed(
            c,
            "per_sphere",
            name,
            sc.spheres.len(),
            "sphere",
            &mut || {
                for (i, cl) in sc.clumps.iter().enumerate() {
                    let r = i * PER_CLUMP..(i + 1) * PER_CLUMP;
                    l.coefficients(cl, &sc.spheres[r.clone()], &mut out[r]);
                }
                black_box(&mut out);
            },
        );
    }

    // What the per-sphere law would cost if the shading table handed over W's Re-independent
    // terms (ShapeTerms) instead of a_sh, a_bs, a_f, s: the MultiSphere loop written out here.
    {
        let set = ShadingCoefficients::from_file(&fixtures().join("w_test.toml")).expect("w_test");
        let sf = ShadingFactor::new(set);
        let terms: Vec<ShapeTerms> = sc
            .spheres
            .iter()
            .map(|s| sf.shape_terms(s.a_sh, s.a_bs, s.a_f, s.s))
            .collect();
        timed(
            c,
            "per_sphere",
            "w_test-Morrison-given-ShapeTerms",
            sc.spheres.len(),
            "sphere",
            &mut || {
                for ((s, t), k) in sc.spheres.iter().zip(&terms).zip(out.iter_mut()) {
                    let re = s.d
                        * (s.ur[0] * s.ur[0] + s.ur[1] * s.ur[1] + s.ur[2] * s.ur[2]).sqrt()
                        / NU;
                    let w = sf.combine(re, t).max(0.0);
                    *k = w * 0.125 * PI * RHO * NU * s.d * SphereCurve::Morrison.cd_re(re) / s.eps;
                }
                black_box(&mut out);
            },
        );
    }

    let per_clump: [(&str, ClumpDrag); 5] = [
        ("HoelzerSommerfeld", law("HoelzerSommerfeldDrag", &[])),
        (
            "HoelzerSommerfeld-DiFelice",
            law("HoelzerSommerfeldDrag", &[("voidage", "DiFelice")]),
        ),
        ("Ganser", law("GanserClumpDrag", &[])),
        (
            "Ganser-isometric",
            law("GanserClumpDrag", &[("dn", "isometric")]),
        ),
        ("HaiderLevenspiel", law("HaiderLevenspielClumpDrag", &[])),
    ];
    let mut out_c = vec![0.0; sc.clumps.len()];
    for (name, l) in &per_clump {
        let ClumpDrag::PerClump(l) = l else {
            unreachable!()
        };
        timed(c, "per_clump", name, sc.clumps.len(), "clump", &mut || {
            for (k, cl) in out_c.iter_mut().zip(&sc.clumps) {
                *k = l.coefficient(cl);
            }
            black_box(&mut out_c);
        });
    }

    let inputs: Vec<DragInput> = sc
        .spheres
        .iter()
        .map(|s| DragInput {
            d: s.d,
            eps: s.eps,
            ur: s.ur,
            rho_f: RHO,
            nu: NU,
        })
        .collect();
    for name in ["Morrison", "Clift", "DiFelice"] {
        let l = drag::by_name(name, ModelType::B, &LawParams::new()).expect("sphere law");
        timed(c, "sphere_path", name, inputs.len(), "sphere", &mut || {
            l.coefficients(&inputs, &mut out);
            black_box(&mut out);
        });
    }

    let what = if wall { "wall" } else { "thread CPU" };
    eprintln!("\n{what} time, mean over all timed iterations (warm-up included), model B:");
    eprintln!(
        "{:<44} {:>10} {:>22}",
        "bench", "ns/unit", "ms per 10,000 clumps"
    );
    for (name, ns, n, unit) in report {
        eprintln!(
            "{name:<44} {:>7.1} /{unit:<6} {:>10.3}",
            ns / n as f64,
            ns * 1e-6
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
