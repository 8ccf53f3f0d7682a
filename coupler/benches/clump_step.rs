// SPDX-License-Identifier: GPL-3.0-or-later
//! The clump part of a coupling step (issue 7, "Speed"): bookkeeping (spheres -> clumps,
//! orientations) + shading lookup + clump drag for 10,000 clumps of 12 spheres (tori), through
//! the same public API the scheduler uses (`Coupling::with_clumps` / `compute`). Target: under
//! 20 ms per step on one core. The time of those stages is taken from the pipeline's own stage
//! timers (`Coupling::stage_times`: clumps + drag), so locate, void fraction and exchange, which
//! the sphere path pays as well, are not in it; the whole step is reported beside it, and the
//! sphere path with the same 120,000 spheres as free spheres for the per-sphere comparison.
//!
//! Run single-threaded and short (2-core machine):
//!   RAYON_NUM_THREADS=1 cargo bench -p tandem --bench clump_step -- \
//!       --warm-up-time 1 --measurement-time 5 --sample-size 10

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::hint::black_box;
use std::time::Duration;
use tandem::case::CaseSpec;
use tandem::clumps::bookkeeping::ClumpKind;
use tandem::clumps::shapes::{generate, Shape};
use tandem::clumps::ClumpProperties;
use tandem::coupling::{ClumpSetup, Coupling, FluidState, Particles};
use tandem::mesh::PolyMesh;

const BOX: f64 = 0.2;
const CELLS: usize = 40;
const CLUMPS: usize = 10_000;
const RADIUS: f64 = 0.5e-3;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn spec(drag: &str) -> CaseSpec {
    toml::from_str(&format!(
        r#"
        [case]
        name = "bench"
        [fluid]
        case_dir = "."
        rho = 1.2
        [dem]
        script = "x"
        [coupling]
        interval = 1
        end_time = 1.0
        model_type = "B"
        [void_fraction]
        model = "centre"
        min = 0.3
        [[forces]]
        {drag}
        [clumps]
        "#
    ))
    .expect("bench case spec")
}

fn kind() -> ClumpKind {
    let t = generate(Shape::Torus { n: 12 }, RADIUS, 1.0).expect("torus");
    let p = ClumpProperties::of(&t);
    ClumpKind::new(t, p)
}

/// 10,000 tori at random positions and orientations, moving and spinning a little.
fn clumps(seed: u64) -> Particles {
    let mut rng = Rng(seed);
    let k = kind();
    let c0 = Vector3::from(k.props.centroid);
    let mut p = Particles::default();
    let mut id = 1;
    for n in 0..CLUMPS {
        let q = UnitQuaternion::from_quaternion(Quaternion::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5));
        let xcm = Vector3::new(0.01 + 0.18 * rng.next(), 0.01 + 0.18 * rng.next(), 0.01 + 0.18 * rng.next());
        let vcm = Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 0.5;
        let omega = Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 10.0;
        for s in &k.template.spheres {
            let arm = q * (Vector3::from(s.x) - c0);
            let (x, v) = (xcm + arm, vcm + omega.cross(&arm));
            p.id.push(id);
            id += 1;
            p.radius.push(s.r);
            p.x.push([x.x, x.y, x.z]);
            p.v.push([v.x, v.y, v.z]);
            p.molecule.push(1 + n as i32);
        }
        let c = &mut p.clumps;
        c.tag.push(1 + n as i32);
        c.kind.push(1);
        c.xcm.push([xcm.x, xcm.y, xcm.z]);
        c.vcm.push([vcm.x, vcm.y, vcm.z]);
        c.omega.push([omega.x, omega.y, omega.z]);
        let qq = q.quaternion();
        c.quat.push([qq.w, qq.i, qq.j, qq.k]);
        c.mass.push(1.0);
    }
    p
}

fn fluid(n: usize) -> FluidState {
    let mut rng = Rng(42);
    FluidState {
        u: (0..n).map(|_| [0.2 * rng.next(), 0.1 * (rng.next() - 0.5), 1.0 + 0.1 * rng.next()]).collect(),
        nu: vec![1.5e-5; n],
        p_kinematic: vec![0.0; n],
        ..Default::default()
    }
}

fn mesh() -> PolyMesh {
    PolyMesh::structured_box(Vector3::zeros(), Vector3::new(BOX, BOX, BOX), [CELLS; 3]).expect("box mesh")
}

fn bench(c: &mut Criterion) {
    let p = clumps(7);
    let f = fluid(CELLS * CELLS * CELLS);
    let mut table = vec![];
    for (name, drag) in [
        ("HoelzerSommerfeld per clump", "model = \"HoelzerSommerfeldDrag\""),
        ("MultiSphere placeholder per sphere", "model = \"MultiSphereDrag\"\ncoefficients = \"placeholder\""),
        ("MultiSphere placeholder + Di Felice", "model = \"MultiSphereDrag\"\ncoefficients = \"placeholder\"\nvoidage = \"DiFelice\""),
    ] {
        let setup = ClumpSetup { kinds: vec![kind()], shading_resolution: tandem::clumps::table::DEFAULT_RESOLUTION, base_dir: ".".into() };
        let mut cp = Coupling::with_clumps(&spec(drag), mesh(), [0.0, 0.0, -9.81], setup).expect("coupling");
        cp.compute(&p, &f).expect("first step");
        let mut clump_part = (Duration::ZERO, 0u64);
        let mut split = (0.0, 0.0);
        c.bench_function(&format!("clump_stages/{name}"), |b| {
            b.iter_custom(|iters| {
                let t0 = cp.stage_times();
                for _ in 0..iters {
                    black_box(cp.compute(&p, &f).unwrap());
                }
                let t1 = cp.stage_times();
                let d = Duration::from_secs_f64((t1.clumps - t0.clumps) + (t1.drag - t0.drag));
                split.0 += t1.clumps - t0.clumps;
                split.1 += t1.drag - t0.drag;
                clump_part.0 += d;
                clump_part.1 += iters;
                d
            })
        });
        let mut whole = (Duration::ZERO, 0u64);
        c.bench_function(&format!("whole_step/{name}"), |b| {
            b.iter_custom(|iters| {
                let w0 = std::time::Instant::now();
                for _ in 0..iters {
                    black_box(cp.compute(&p, &f).unwrap());
                }
                let d = w0.elapsed();
                whole.0 += d;
                whole.1 += iters;
                d
            })
        });
        let per = |t: (Duration, u64)| t.0.as_secs_f64() / t.1.max(1) as f64;
        let it = clump_part.1.max(1) as f64;
        table.push((name, per(clump_part), split.0 / it, split.1 / it, per(whole)));
    }
    // The sphere path on the same spheres (no clumps, Schiller-Naumann per sphere).
    let mut free = p.clone();
    free.molecule.clear();
    free.clumps = Default::default();
    let mut sphere_spec = spec("model = \"SchillerNaumannDrag\"");
    sphere_spec.clumps = None;
    let mut cp = Coupling::new(&sphere_spec, mesh(), [0.0, 0.0, -9.81]).expect("coupling");
    cp.compute(&free, &f).expect("first step");
    let mut drag = (Duration::ZERO, 0u64);
    c.bench_function("sphere_path/SchillerNaumann drag stage", |b| {
        b.iter_custom(|iters| {
            let t0 = cp.stage_times();
            for _ in 0..iters {
                black_box(cp.compute(&free, &f).unwrap());
            }
            let d = Duration::from_secs_f64(cp.stage_times().drag - t0.drag);
            drag.0 += d;
            drag.1 += iters;
            d
        })
    });
    let n = (CLUMPS * 12) as f64;
    println!("\n{CLUMPS} tori of 12 spheres ({} spheres), {}^3 cells:", n, CELLS);
    println!("  {:<38} {:>16} {:>12} {:>12} {:>10} {:>14}", "drag", "clumps+drag ms", "ns/sphere", "bookkeep ms", "drag ms", "whole step ms");
    for (name, part, book, drag, whole) in table {
        println!("  {:<38} {:>16.2} {:>12.0} {:>12.2} {:>10.2} {:>14.2}", name, part * 1e3, part / n * 1e9, book * 1e3, drag * 1e3, whole * 1e3);
    }
    let d = drag.0.as_secs_f64() / drag.1.max(1) as f64;
    println!("  {:<38} {:>16.2} {:>12.0}", "sphere path, drag stage only", d * 1e3, d / n * 1e9);
}

criterion_group!(benches, bench);
criterion_main!(benches);
