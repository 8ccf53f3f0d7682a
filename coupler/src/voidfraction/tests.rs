// SPDX-License-Identifier: GPL-3.0-or-later
use super::*;
use crate::mesh::{CellLocator, PolyMesh, Vec3};

fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

struct Cloud {
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    r: Vec<f64>,
}

fn cloud(n: usize, lo: [f64; 3], hi: [f64; 3], r: f64, seed: u64) -> Cloud {
    let mut s = seed;
    let mut c = Cloud {
        x: vec![],
        v: vec![],
        r: vec![],
    };
    for _ in 0..n {
        c.x.push([0, 1, 2].map(|k| lo[k] + lcg(&mut s) * (hi[k] - lo[k])));
        c.v.push([lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5]);
        c.r.push(r * (0.5 + lcg(&mut s)));
    }
    c
}

fn run(
    mesh: &PolyMesh,
    c: &Cloud,
    eps_min: f64,
) -> (VoidFractionFields, VoidFractionReport, Vec<Option<usize>>) {
    let loc = CellLocator::new(mesh);
    let mut cells = vec![None; c.r.len()];
    loc.locate_many(&c.x, &mut cells);
    let model = by_name("centre", eps_min).unwrap();
    let sph = Spheres {
        x: &c.x,
        v: &c.v,
        r: &c.r,
        volume_scale: None,
        id: None,
    };
    let mut map = SphereCellMap::default();
    let mut out = VoidFractionFields::default();
    let rep = model
        .compute(mesh, &loc, &sph, &cells, &mut map, &mut out)
        .unwrap();
    (out, rep, cells)
}

#[test]
fn centre_conserves_particle_volume() {
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(0.01, 0.02, 0.01), [4, 8, 4]).unwrap();
    let c = cloud(500, [0.0; 3], [0.01, 0.02, 0.01], 1e-4, 3);
    let (out, rep, _) = run(&mesh, &c, 0.01);
    assert_eq!(rep.clamped_cells, 0);
    assert_eq!(rep.lost_spheres, 0);
    let total: f64 = c.r.iter().map(|&r| sphere_volume(r)).sum();
    let mapped: f64 = out
        .eps
        .iter()
        .zip(mesh.cell_volumes())
        .map(|(e, v)| (1.0 - e) * v)
        .sum();
    assert!(
        (mapped - total).abs() / total < 1e-12,
        "{mapped} vs {total}"
    );
    assert!((rep.deposited_volume - total).abs() / total < 1e-14);
    assert_eq!(rep.lost_volume, 0.0);
}

#[test]
fn centre_on_graded_fixture_conserves_and_sees_its_cell() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/mesh/distorted_binary");
    let mesh = PolyMesh::read_case(&dir).unwrap();
    let b = mesh.bounds();
    let c = cloud(
        300,
        [b.min.x, b.min.y, b.min.z],
        [b.max.x, b.max.y, b.max.z],
        5e-5,
        11,
    );
    let (out, rep, cells) = run(&mesh, &c, 1e-6);
    // Some random points in the bounding box are outside the skewed block: reported, not dropped.
    let lost = cells.iter().filter(|c| c.is_none()).count();
    assert!(lost > 0);
    assert_eq!(rep.lost_spheres, lost);
    let (mut inside, mut outside) = (0.0, 0.0);
    for (i, cell) in cells.iter().enumerate() {
        let v = sphere_volume(c.r[i]);
        if cell.is_some() {
            inside += v
        } else {
            outside += v
        }
    }
    assert!((rep.lost_volume - outside).abs() <= 1e-14 * outside);
    let mapped: f64 = out
        .eps
        .iter()
        .zip(mesh.cell_volumes())
        .map(|(e, v)| (1.0 - e) * v)
        .sum();
    assert!((mapped - inside).abs() / inside < 1e-12);
    for (i, ci) in cells.iter().enumerate() {
        let e = ci.map_or(1.0, |c| out.eps[c]);
        assert_eq!(out.sphere_eps[i], e);
    }
}

#[test]
fn clamping_is_counted() {
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1e-3, 1e-3, 1e-3), [2, 1, 1]).unwrap();
    // Ten spheres of r = 0.2 mm in cell 0 (V = 5e-10 m^3): solid fraction 0.67.
    let c = Cloud {
        x: vec![[2.5e-4, 5e-4, 5e-4]; 10],
        v: vec![[0.0; 3]; 10],
        r: vec![2e-4; 10],
    };
    let (out, rep, _) = run(&mesh, &c, 0.4);
    assert_eq!(rep.clamped_cells, 1);
    assert!((rep.min_eps_unclamped - (1.0 - 10.0 * sphere_volume(2e-4) / 5e-10)).abs() < 1e-12);
    assert_eq!(out.eps, vec![0.4, 1.0]);
    assert_eq!(out.sphere_eps, vec![0.4; 10]);
}

#[test]
fn bad_inputs_are_errors() {
    assert!(matches!(
        by_name("centre", 0.0),
        Err(VoidFractionError::BadParam { .. })
    ));
    let e = by_name("noSuchModel", 0.3)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("centre"), "{e}");
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), [1, 1, 1]).unwrap();
    let loc = CellLocator::new(&mesh);
    let x = [[0.5; 3]; 2];
    let sph = Spheres {
        x: &x,
        v: &x[..1],
        r: &[0.1, 0.1],
        volume_scale: None,
        id: None,
    };
    let r = Centre::new(0.3).unwrap().compute(
        &mesh,
        &loc,
        &sph,
        &[Some(0), Some(0)],
        &mut Default::default(),
        &mut Default::default(),
    );
    assert!(matches!(
        r,
        Err(VoidFractionError::Length { what: "v", .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Point-sampling models: "divided" and "bigParticle".

/// A graded box: the unit structured box with its points mapped by monotone, non-linear
/// functions per axis (cell widths vary by ~3-5x), scaled to `size`.
fn graded_box(size: [f64; 3], n: [usize; 3]) -> PolyMesh {
    let m = PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), n).unwrap();
    let g = |t: f64, k: usize| {
        let t = t.clamp(0.0, 1.0);
        size[k]
            * match k {
                0 => t.powf(1.6),
                1 => 1.0 - (1.0 - t).powf(1.4),
                _ => 0.5 * (t + t * t),
            }
    };
    m.with_points_mapped(|p| Vec3::new(g(p.x, 0), g(p.y, 1), g(p.z, 2))).unwrap()
}

/// A truncated pyramid of hexahedra: x and y taper with z, faces stay planar, the domain convex
/// but not a box (its side walls are slanted).
fn frustum(n: [usize; 3]) -> PolyMesh {
    let m = PolyMesh::structured_box(Vec3::new(-0.005, -0.005, 0.0), Vec3::new(0.01, 0.01, 0.02), n).unwrap();
    m.with_points_mapped(|p| {
        let s = 1.0 - 20.0 * p.z;
        Vec3::new(p.x * s, p.y * s, p.z)
    })
    .unwrap()
}

fn run_with(
    model: &dyn VoidFractionModel,
    mesh: &PolyMesh,
    loc: &CellLocator,
    c: &Cloud,
) -> (
    VoidFractionFields,
    VoidFractionReport,
    Vec<Option<usize>>,
    SphereCellMap,
) {
    let mut cells = vec![None; c.r.len()];
    loc.locate_many(&c.x, &mut cells);
    let sph = Spheres {
        x: &c.x,
        v: &c.v,
        r: &c.r,
        volume_scale: None,
        id: None,
    };
    let mut map = SphereCellMap::default();
    let mut out = VoidFractionFields::default();
    let rep = model
        .compute(mesh, loc, &sph, &cells, &mut map, &mut out)
        .unwrap();
    (out, rep, cells, map)
}

fn sampled_models(eps_min: f64) -> Vec<Box<dyn VoidFractionModel>> {
    vec![
        by_name("divided", eps_min).unwrap(),
        by_name("bigParticle", eps_min).unwrap(),
    ]
}

#[test]
fn names_are_registered() {
    for &n in NAMES {
        assert_eq!(by_name(n, 0.3).unwrap().name(), n);
    }
    assert!(NAMES.contains(&"divided") && NAMES.contains(&"bigParticle"));
    assert!(matches!(
        Divided::new(1.5),
        Err(VoidFractionError::BadParam { .. })
    ));
    for p in [0, BigParticle::MAX_POINTS + 1] {
        assert!(matches!(
            BigParticle::new(0.3, p),
            Err(VoidFractionError::BadParam {
                param: "points",
                ..
            })
        ));
    }
    assert_eq!(BigParticle::new(0.3, 57).unwrap().points(), 57);
}

#[test]
fn divided_satellites_are_cfdems() {
    let o = divided::satellite_offsets();
    assert_eq!(o.len(), 29);
    assert_eq!(o[0], [0.0; 3]);
    let r1 = (1.0f64 / 29.0).cbrt();
    let r2 = (15.0f64 / 29.0).cbrt();
    // Equal volumes: inner ball 1/29, two shells of 14/29 each.
    assert!((r1.powi(3) * 29.0 - 1.0).abs() < 1e-13);
    assert!(((r2.powi(3) - r1.powi(3)) * 29.0 - 14.0).abs() < 1e-12);
    assert!(((1.0 - r2.powi(3)) * 29.0 - 14.0).abs() < 1e-12);
    let ra = 0.75 * (r2.powi(4) - r1.powi(4)) / (r2.powi(3) - r1.powi(3));
    let rb = 0.75 * (1.0 - r2.powi(4)) / (1.0 - r2.powi(3));
    assert!(r1 < ra && ra < r2 && r2 < rb && rb < 1.0);
    for (shell, r) in [(&o[1..15], ra), (&o[15..29], rb)] {
        let (mut axis, mut diag) = (0, 0);
        for p in shell {
            let a = p.map(|x| x.abs() / r);
            assert!(((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() - 1.0).abs() < 1e-14);
            let zeros = a.iter().filter(|x| **x < 1e-14).count();
            if zeros == 2 {
                axis += 1;
            } else {
                // theta = pi/4, 3pi/4; zeta = pi/4 + k pi/2: (+-1/2, +-1/2, +-1/sqrt2).
                assert!((a[0] - 0.5).abs() < 1e-14 && (a[1] - 0.5).abs() < 1e-14);
                assert!((a[2] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-14);
                diag += 1;
            }
        }
        assert_eq!((axis, diag), (6, 8));
    }
    let mean = (0..3)
        .map(|k| o.iter().map(|p| p[k]).sum::<f64>())
        .collect::<Vec<_>>();
    assert!(mean.iter().all(|m| m.abs() < 1e-14), "{mean:?}");
}

#[test]
fn ball_points_are_an_equal_volume_sampling() {
    for m in [1, 2, 29, 200, 1000] {
        let p = big_particle::ball_points(m);
        assert_eq!(p.len(), m);
        assert!(p
            .iter()
            .all(|q| q[0] * q[0] + q[1] * q[1] + q[2] * q[2] < 1.0));
        if m >= 200 {
            // Centroid ~0 and second moment ~3/5 (uniform ball).
            let n = m as f64;
            for k in 0..3 {
                let c = p.iter().map(|q| q[k]).sum::<f64>() / n;
                assert!(c.abs() < 0.02, "m {m} axis {k} centroid {c}");
            }
            let r2 = p
                .iter()
                .map(|q| q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
                .sum::<f64>()
                / n;
            assert!((r2 / 0.6 - 1.0).abs() < 0.02, "m {m}: <r^2> = {r2}");
        }
    }
    // Distinct projections on every axis: points cross an axis-aligned face one at a time.
    let p = big_particle::ball_points(BigParticle::DEFAULT_POINTS);
    for k in 0..3 {
        let mut x: Vec<f64> = p.iter().map(|q| q[k]).collect();
        x.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let gap = x
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        assert!(gap > 1e-6, "axis {k}: min gap {gap}");
    }
}

/// Total deposited volume equals total particle volume, every sphere's weights sum to 1, on a
/// structured and a graded box, for spheres away from the walls.
#[test]
fn sampled_models_conserve_volume_structured_and_graded() {
    let size = [0.02, 0.04, 0.02];
    let meshes = [
        (
            "structured",
            PolyMesh::structured_box(
                Vec3::zeros(),
                Vec3::new(size[0], size[1], size[2]),
                [8, 16, 8],
            )
            .unwrap(),
        ),
        ("graded", graded_box(size, [8, 16, 8])),
    ];
    for (mname, mesh) in &meshes {
        let loc = CellLocator::new(mesh);
        for (model, r, n) in [("divided", 6e-4, 80), ("bigParticle", 1e-3, 20)] {
            let margin = 1.5 * r + 1e-6; // cloud radii are r * (0.5..1.5)
            let c = cloud(
                n,
                [margin; 3],
                [size[0] - margin, size[1] - margin, size[2] - margin],
                r,
                7,
            );
            let m = by_name(model, 1e-9).unwrap();
            let (out, rep, _, map) = run_with(m.as_ref(), mesh, &loc, &c);
            let total: f64 = c.r.iter().map(|&r| sphere_volume(r)).sum();
            let solid: f64 = out.solid_volume.iter().sum();
            assert!(
                (solid - total).abs() / total < 1e-10,
                "{model} on {mname}: {solid} vs {total}"
            );
            if rep.clamped_cells == 0 {
                let mapped: f64 = out
                    .eps
                    .iter()
                    .zip(mesh.cell_volumes())
                    .map(|(e, v)| (1.0 - e) * v)
                    .sum();
                assert!((mapped - total).abs() / total < 1e-10, "{model} on {mname}");
            } else {
                // Only where a graded cell is swallowed by a sphere (sampling noise > 1).
                assert_ne!(*mname, "structured", "{model}: unexpected clamping");
            }
            assert_eq!(rep.lost_spheres, 0);
            assert!(rep.lost_volume <= 1e-12 * total);
            assert!((rep.deposited_volume - total).abs() / total < 1e-12);
            let mut multi = 0;
            for i in 0..c.r.len() {
                let (cells, w) = map.sphere(i);
                let sw: f64 = w.iter().sum();
                assert!(
                    (sw - 1.0).abs() < 1e-12,
                    "{model} on {mname}: sphere {i} sums to {sw}"
                );
                let mut u = cells.to_vec();
                u.sort();
                u.dedup();
                assert_eq!(u.len(), cells.len(), "duplicate cell entries");
                multi += usize::from(cells.len() > 1);
            }
            // The test is not vacuous: many spheres straddle faces.
            assert!(
                multi * 3 > c.r.len(),
                "{model} on {mname}: only {multi} straddle"
            );
        }
    }
}

/// On the skewed fixture (and at its walls) every located sphere keeps its whole volume: sample
/// points outside the mesh give their share to the centre cell.
#[test]
fn sampled_models_conserve_volume_on_distorted_fixture_and_at_walls() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/mesh/distorted_binary");
    let mesh = PolyMesh::read_case(&dir).unwrap();
    let loc = CellLocator::new(&mesh);
    let b = mesh.bounds();
    let h = mesh
        .cell_volumes()
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .cbrt();
    let c = cloud(
        200,
        [b.min.x, b.min.y, b.min.z],
        [b.max.x, b.max.y, b.max.z],
        0.4 * h,
        5,
    );
    for m in sampled_models(1e-9) {
        let (out, rep, cells, map) = run_with(m.as_ref(), &mesh, &loc, &c);
        let (mut inside, mut outside) = (0.0, 0.0);
        for (i, cell) in cells.iter().enumerate() {
            let v = sphere_volume(c.r[i]);
            let (cs, w) = map.sphere(i);
            match cell {
                Some(_) => {
                    inside += v;
                    assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                }
                None => {
                    outside += v;
                    assert!(cs.is_empty());
                }
            }
        }
        assert!(outside > 0.0);
        let solid: f64 = out.solid_volume.iter().sum();
        assert!((solid - inside).abs() / inside < 1e-10, "{}", m.name());
        assert!((rep.lost_volume - outside).abs() <= 1e-10 * outside);
    }
    // A sphere touching a wall of a structured box: its outside satellites land in the centre cell.
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1e-3, 1e-3, 1e-3), [2, 2, 2]).unwrap();
    let loc = CellLocator::new(&mesh);
    let c = Cloud {
        x: vec![[1e-4, 2.5e-4, 2.5e-4]],
        v: vec![[0.0; 3]],
        r: vec![1.5e-4],
    };
    let (_, rep, cells, map) =
        run_with(by_name("divided", 0.01).unwrap().as_ref(), &mesh, &loc, &c);
    let (cs, w) = map.sphere(0);
    assert_eq!(cs, &[cells[0].unwrap() as u32]);
    assert_eq!(w, &[1.0]);
    assert_eq!(rep.lost_volume, 0.0);
}

/// Fraction of the particle volume in each cell along a path of `steps` + 1 positions.
fn fractions_along(
    model: &dyn VoidFractionModel,
    mesh: &PolyMesh,
    r: f64,
    from: [f64; 3],
    to: [f64; 3],
    steps: usize,
) -> Vec<Vec<f64>> {
    let loc = CellLocator::new(mesh);
    let vp = sphere_volume(r);
    (0..=steps)
        .map(|s| {
            let t = s as f64 / steps as f64;
            let c = Cloud {
                x: vec![[0, 1, 2].map(|k| from[k] + t * (to[k] - from[k]))],
                v: vec![[0.0; 3]],
                r: vec![r],
            };
            // Unclamped solid volume: a cell swallowed by a big sphere may be clamped.
            let (out, _, _, _) = run_with(model, mesh, &loc, &c);
            out.solid_volume.iter().map(|v| v / vp).collect()
        })
        .collect()
}

/// Largest change of any cell's particle fraction between consecutive positions, and the number
/// of steps in which anything changed.
fn max_jump(f: &[Vec<f64>]) -> (f64, usize) {
    let (mut mx, mut changes) = (0.0f64, 0);
    for w in f.windows(2) {
        let j = w[0]
            .iter()
            .zip(&w[1])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        mx = mx.max(j);
        changes += usize::from(j > 1e-9);
    }
    (mx, changes)
}

/// Crossing a face in small steps: "centre" moves the whole particle at once, "divided" in steps
/// of at most 9/29 (CFDEM's satellites: centre + 8 axis points share the face-normal coordinate),
/// "bigParticle" in steps of a few 1/M.
#[test]
fn crossing_a_face_is_gradual() {
    // Divided: 1 mm cells, d = 0.6 mm, x from 1.5 to 2.5 mm across the face x = 2 mm.
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(4e-3, 4e-3, 4e-3), [4, 4, 4]).unwrap();
    let (from, to) = ([1.5e-3, 2.5e-3, 2.5e-3], [2.5e-3, 2.5e-3, 2.5e-3]);
    let centre = fractions_along(&Centre::new(0.01).unwrap(), &mesh, 3e-4, from, to, 400);
    let divided = fractions_along(&Divided::new(0.01).unwrap(), &mesh, 3e-4, from, to, 400);
    let (jc, nc) = max_jump(&centre);
    let (jd, nd) = max_jump(&divided);
    assert!((jc - 1.0).abs() < 1e-12 && nc == 1, "centre {jc} {nc}");
    assert!(jd <= 9.0 / 29.0 + 1e-12, "divided max jump {jd}");
    assert_eq!(nd, 9, "divided: one change per distinct satellite x level");
    for f in &divided {
        assert!((f.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
    // bigParticle: 1 mm cells, r = 1.2 mm, x from 2 to 4 mm in steps of 0.01 mm (R/120).
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(6e-3, 6e-3, 6e-3), [6, 6, 6]).unwrap();
    let r = 1.2e-3;
    let (from, to) = ([2e-3, 3.4e-3, 3.4e-3], [4e-3, 3.4e-3, 3.4e-3]);
    let big = BigParticle::new(0.01, BigParticle::DEFAULT_POINTS).unwrap();
    let f = fractions_along(&big, &mesh, r, from, to, 200);
    let (jb, nb) = max_jump(&f);
    println!("bigParticle: max jump {jb}, {nb} changing steps of 200");
    assert!(jb <= 4.0 / 200.0 + 1e-12, "bigParticle max jump {jb}");
    assert!(nb > 150, "{nb}");
    // Accuracy: the share beyond the plane x = 3 mm against the exact spherical cap.
    let mut worst = 0.0f64;
    for (s, fs) in f.iter().enumerate() {
        let xc = from[0] + (to[0] - from[0]) * s as f64 / 200.0;
        let beyond: f64 = mesh
            .cell_centres()
            .iter()
            .zip(fs)
            .filter(|(c, _)| c.x > 3e-3)
            .map(|(_, w)| w)
            .sum();
        let a = ((3e-3 - xc) / r).clamp(-1.0, 1.0);
        let cap = (1.0 - a) * (1.0 - a) * (2.0 + a) / 4.0;
        worst = worst.max((beyond - cap).abs());
    }
    println!("bigParticle: worst planar-cut error {worst}");
    assert!(worst < 0.03, "{worst}");
}

/// A sphere well inside one cell: all its sample points land there (checked point by point and
/// through the per-point path), and the fast path gives the same single entry.
#[test]
fn sphere_inside_one_cell_stays_there() {
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(3e-3, 3e-3, 3e-3), [3, 3, 3]).unwrap();
    let loc = CellLocator::new(&mesh);
    let p = [1.37e-3, 1.52e-3, 1.61e-3];
    let r = 1e-4;
    let cell = loc.locate(p).unwrap();
    let c = Cloud {
        x: vec![p],
        v: vec![[0.0; 3]],
        r: vec![r],
    };
    let sph = Spheres {
        x: &c.x,
        v: &c.v,
        r: &c.r,
        volume_scale: None,
        id: None,
    };
    let div = Divided::new(0.3).unwrap();
    let big = BigParticle::new(0.3, 500).unwrap();
    for o in divided::satellite_offsets().iter().chain(big.offsets()) {
        let q = [0, 1, 2].map(|k| p[k] + r * o[k]);
        assert_eq!(loc.locate(q), Some(cell));
    }
    let mut map = SphereCellMap::default();
    let models: [(&dyn VoidFractionModel, bool); 4] =
        [(&div, false), (&div, true), (&big, false), (&big, true)];
    for (m, fast) in models {
        if fast {
            m.distribute(&mesh, &loc, &sph, &[Some(cell)], &mut map);
        } else if m.name() == "divided" {
            div.distribute_slow(&loc, &sph, &[Some(cell)], &mut map);
        } else {
            big.distribute_slow(&loc, &sph, &[Some(cell)], &mut map);
        }
        let (cs, w) = map.sphere(0);
        assert_eq!(cs, &[cell as u32], "{} fast {fast}", m.name());
        assert_eq!(w, &[1.0]);
    }
}

/// The whole-sphere-in-one-cell shortcut changes nothing: same maps as locating every point, on
/// a structured and a graded mesh, spheres anywhere (also at walls).
#[test]
fn fast_path_matches_per_point_path() {
    let size = [0.01, 0.02, 0.01];
    let meshes = [
        PolyMesh::structured_box(
            Vec3::zeros(),
            Vec3::new(size[0], size[1], size[2]),
            [4, 8, 4],
        )
        .unwrap(),
        graded_box(size, [4, 8, 4]),
    ];
    let div = Divided::new(0.3).unwrap();
    let big = BigParticle::new(0.3, 100).unwrap();
    for mesh in &meshes {
        let loc = CellLocator::new(mesh);
        for (name, r) in [("divided", 3e-4), ("bigParticle", 1e-3)] {
            let c = cloud(300, [0.0; 3], size, r, 17);
            let mut cells = vec![None; c.r.len()];
            loc.locate_many(&c.x, &mut cells);
            let sph = Spheres {
                x: &c.x,
                v: &c.v,
                r: &c.r,
                volume_scale: None,
                id: None,
            };
            let (mut fast, mut slow) = (SphereCellMap::default(), SphereCellMap::default());
            if name == "divided" {
                div.distribute(mesh, &loc, &sph, &cells, &mut fast);
                div.distribute_slow(&loc, &sph, &cells, &mut slow);
            } else {
                big.distribute(mesh, &loc, &sph, &cells, &mut fast);
                big.distribute_slow(&loc, &sph, &cells, &mut slow);
            }
            let mut single = 0;
            for i in 0..c.r.len() {
                assert_eq!(fast.sphere(i), slow.sphere(i), "{name} sphere {i}");
                single += usize::from(fast.sphere(i).0.len() == 1);
                if name == "divided" {
                    // Weights are whole numbers of satellites.
                    for w in fast.sphere(i).1 {
                        assert!((w * 29.0 - (w * 29.0).round()).abs() < 1e-12);
                    }
                }
            }
            assert!(single > 0 && single < c.r.len(), "{name}: {single}");
        }
    }
}

/// Reusing a moved sphere's entries within its slack changes nothing: over 40 steps of small and
/// large random moves (spheres anywhere, also across walls, the L-shape's corner and the
/// frustum's slanted walls; radii and
/// the sphere count changing now and then), the maps equal those of locating every point afresh,
/// and rows are really reused (and really recomputed) except on the two fixtures with warped
/// faces, where none may be.
#[test]
fn reuse_within_slack_matches_locating_afresh() {
    let fixture = |name: &str| PolyMesh::read_case(&std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mesh").join(name)).unwrap();
    let size = [0.01, 0.02, 0.01];
    let meshes = [
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(size[0], size[1], size[2]), [4, 8, 4]).unwrap(),
        graded_box(size, [4, 8, 4]),
        fixture("distorted_binary"),
        fixture("lshape_ascii"),
        frustum([4, 4, 8]),
    ];
    for (k, mesh) in meshes.iter().enumerate() {
        let loc = CellLocator::new(mesh);
        assert_eq!(loc.knows_outside(), !matches!(k, 2 | 3), "mesh {k}: convex with planar faces?");
        let (lo, hi, h) = box_and_cell_size(mesh);
        for (model, r) in [(Divided::new(0.3).unwrap(), 0.3 * h), (BigParticle::new(0.3, 100).unwrap(), 0.6 * h)] {
            let mut c = cloud(300, lo, hi, r, 11 + k as u64);
            let mut seed = 99 + k as u64;
            let (mut reused, mut rows) = (0, 0);
            let (mut kept, mut fresh) = (SphereCellMap::default(), SphereCellMap::default());
            for step in 0..40 {
                // Mostly jiggling (reused), every 7th step a jump of a tenth of a cell (many not).
                let scale = if step % 7 == 6 { 0.1 * h } else { 1e-3 * h };
                for x in c.x.iter_mut() {
                    for a in x.iter_mut() {
                        *a += scale * (lcg(&mut seed) - 0.5);
                    }
                }
                if step % 11 == 5 {
                    c.r[3] *= 1.01;
                    c.x.truncate(290);
                    c.v.truncate(290);
                    c.r.truncate(290);
                }
                if step % 11 == 9 {
                    let more = cloud(10, lo, hi, r, step as u64);
                    c.x.extend(more.x);
                    c.v.extend(more.v);
                    c.r.extend(more.r);
                }
                let mut cells = vec![None; c.r.len()];
                loc.locate_many(&c.x, &mut cells);
                let sph = Spheres { x: &c.x, v: &c.v, r: &c.r, volume_scale: None, id: None };
                model.distribute(mesh, &loc, &sph, &cells, &mut kept);
                model.distribute_afresh(&loc, &sph, &cells, &mut fresh);
                assert_eq!(kept.n_spheres(), c.r.len());
                for i in 0..c.r.len() {
                    assert_eq!(kept.sphere(i), fresh.sphere(i), "mesh {k}, {} step {step}, sphere {i}", model.name());
                }
                reused += model.reused_last_step();
                rows += c.r.len();
            }
            if k == 2 || k == 3 {
                // Warped faces: the cells' plane regions overlap, no depth vouches for a cell.
                assert_eq!(reused, 0, "mesh {k} (warped), {}: {reused} of {rows} rows reused", model.name());
            } else {
                assert!(reused > rows / 4 && reused < rows, "mesh {k}, {}: {reused} of {rows} rows reused", model.name());
            }
        }
    }
}

/// Spheres creeping in one direction (a bed settling or drifting: each step a fiftieth of a cell)
/// are reused while within their slack and located again once past it: small moves do not add
/// up unseen, the maps equal those of locating every point afresh at every step, also as spheres
/// cross walls and, on the frustum, its slanted faces.
#[test]
fn creeping_spheres_are_relocated_once_past_their_slack() {
    let size = [0.01, 0.02, 0.01];
    let meshes = [
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(size[0], size[1], size[2]), [4, 8, 4]).unwrap(),
        graded_box(size, [4, 8, 4]),
        frustum([4, 4, 8]),
    ];
    let dir = [0.8, 0.5, -0.33];
    for (k, mesh) in meshes.iter().enumerate() {
        let loc = CellLocator::new(mesh);
        let (lo, hi, h) = box_and_cell_size(mesh);
        for (model, r) in [(Divided::new(0.3).unwrap(), 0.3 * h), (BigParticle::new(0.3, 100).unwrap(), 0.6 * h)] {
            let mut c = cloud(300, lo, hi, r, 5 + k as u64);
            let mut seed = 7 + k as u64;
            let (mut reused, mut rows) = (0, 0);
            let (mut kept, mut fresh) = (SphereCellMap::default(), SphereCellMap::default());
            for step in 0..60 {
                for x in c.x.iter_mut() {
                    for (a, d) in x.iter_mut().zip(dir) {
                        *a += 0.02 * h * d + 1e-4 * h * (lcg(&mut seed) - 0.5);
                    }
                }
                let mut cells = vec![None; c.r.len()];
                loc.locate_many(&c.x, &mut cells);
                let sph = Spheres { x: &c.x, v: &c.v, r: &c.r, volume_scale: None, id: None };
                model.distribute(mesh, &loc, &sph, &cells, &mut kept);
                model.distribute_afresh(&loc, &sph, &cells, &mut fresh);
                for i in 0..c.r.len() {
                    assert_eq!(kept.sphere(i), fresh.sphere(i), "mesh {k}, {} step {step}, sphere {i}", model.name());
                }
                reused += model.reused_last_step();
                rows += c.r.len();
            }
            assert!(reused > 0 && reused < rows, "mesh {k}, {}: {reused} of {rows} rows reused", model.name());
        }
    }
}

/// Rows reordered between steps (as LIGGGHTS' spatial sort and MPI migration do) keep their
/// reuse when the spheres carry their ids: the maps equal locating afresh, and exactly as many
/// rows are reused as without the reordering. Without ids hardly any are.
#[test]
fn reordered_rows_are_followed_by_their_ids() {
    let size = [0.01, 0.02, 0.01];
    let mesh = graded_box(size, [4, 8, 4]);
    let loc = CellLocator::new(&mesh);
    let (lo, hi, h) = box_and_cell_size(&mesh);
    let run = |reorder: bool, with_ids: bool| -> (usize, usize) {
        let model = Divided::new(0.3).unwrap();
        // The spheres in id order; each step presents them in another row order.
        let mut c = cloud(300, lo, hi, 0.3 * h, 31);
        let mut seed = 5;
        let (mut kept, mut fresh) = (SphereCellMap::default(), SphereCellMap::default());
        let (mut reused, mut rows) = (0, 0);
        for step in 0..10usize {
            for x in c.x.iter_mut() {
                for a in x.iter_mut() {
                    *a += 1e-3 * h * (lcg(&mut seed) - 0.5);
                }
            }
            let mut order: Vec<usize> = (0..300).collect();
            if reorder {
                order.rotate_left(37 * step % 300);
                order.swap(step, 299 - step);
            }
            let x: Vec<[f64; 3]> = order.iter().map(|&k| c.x[k]).collect();
            let v: Vec<[f64; 3]> = order.iter().map(|&k| c.v[k]).collect();
            let r: Vec<f64> = order.iter().map(|&k| c.r[k]).collect();
            let id: Vec<i32> = order.iter().map(|&k| k as i32 + 1).collect();
            let mut cells = vec![None; 300];
            loc.locate_many(&x, &mut cells);
            let sph = Spheres { x: &x, v: &v, r: &r, volume_scale: None, id: with_ids.then_some(&id[..]) };
            model.distribute(&mesh, &loc, &sph, &cells, &mut kept);
            model.distribute_afresh(&loc, &sph, &cells, &mut fresh);
            for i in 0..300 {
                assert_eq!(kept.sphere(i), fresh.sphere(i), "step {step}, row {i}");
            }
            if step > 0 {
                reused += model.reused_last_step();
                rows += 300;
            }
        }
        (reused, rows)
    };
    let (in_place, rows) = run(false, true);
    assert!(in_place > rows * 9 / 10, "{in_place} of {rows} rows reused in place");
    assert_eq!(run(true, true).0, in_place, "reordered rows with ids");
    assert_eq!(run(false, false).0, in_place, "rows in place without ids");
    let lost = run(true, false).0;
    assert!(lost < rows / 10, "reordered rows without ids: {lost} of {rows} reused");
}

/// What a model remembers from one mesh is not reused on another: the same spheres, first on a
/// box, then on a graded box of the same cell count (so that cell numbers and positions look
/// alike), give the graded box's own maps.
#[test]
fn a_model_moved_to_another_mesh_locates_afresh() {
    let size = [0.01, 0.02, 0.01];
    let (a, b) = (PolyMesh::structured_box(Vec3::zeros(), Vec3::new(size[0], size[1], size[2]), [4, 8, 4]).unwrap(), graded_box(size, [4, 8, 4]));
    let model = Divided::new(0.3).unwrap();
    let c = cloud(300, [0.0; 3], size, 3e-4, 23);
    let sph = Spheres { x: &c.x, v: &c.v, r: &c.r, volume_scale: None, id: None };
    let (mut map, mut fresh) = (SphereCellMap::default(), SphereCellMap::default());
    for mesh in [&a, &b] {
        let loc = CellLocator::new(mesh);
        let mut cells = vec![None; c.r.len()];
        loc.locate_many(&c.x, &mut cells);
        model.distribute(mesh, &loc, &sph, &cells, &mut map);
        model.distribute_afresh(&loc, &sph, &cells, &mut fresh);
        assert_eq!(model.reused_last_step(), 0);
        for i in 0..c.r.len() {
            assert_eq!(map.sphere(i), fresh.sphere(i), "sphere {i}");
        }
    }
}

/// Rows split between threads (three workers over 7000 spheres, uneven parts) give the map of
/// one thread and of locating afresh, at the first step and when reusing at the next ones.
#[test]
fn rows_split_between_threads_give_the_same_map() {
    let size = [0.01, 0.02, 0.01];
    let mesh = graded_box(size, [6, 12, 6]);
    let loc = CellLocator::new(&mesh);
    let (_, _, h) = box_and_cell_size(&mesh);
    let mut c = cloud(7000, [0.0; 3], size, 0.3 * h, 5);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let (split, single) = (Divided::new(0.3).unwrap(), Divided::new(0.3).unwrap());
    let mut seed = 17;
    let (mut a, mut b, mut fresh) = (SphereCellMap::default(), SphereCellMap::default(), SphereCellMap::default());
    let mut reused = 0;
    for step in 0..4 {
        for x in c.x.iter_mut() {
            for v in x.iter_mut() {
                *v += 1e-3 * h * (lcg(&mut seed) - 0.5);
            }
        }
        let mut cells = vec![None; c.r.len()];
        loc.locate_many(&c.x, &mut cells);
        let sph = Spheres { x: &c.x, v: &c.v, r: &c.r, volume_scale: None, id: None };
        pool.install(|| split.distribute(&mesh, &loc, &sph, &cells, &mut a));
        rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| single.distribute(&mesh, &loc, &sph, &cells, &mut b));
        split.distribute_afresh(&loc, &sph, &cells, &mut fresh);
        assert_eq!(a.n_spheres(), c.r.len());
        for i in 0..c.r.len() {
            assert_eq!(a.sphere(i), fresh.sphere(i), "step {step}, sphere {i}");
            assert_eq!(a.sphere(i), b.sphere(i), "step {step}, sphere {i}");
        }
        reused += split.reused_last_step();
        assert_eq!(split.reused_last_step(), single.reused_last_step(), "step {step}");
    }
    assert!(reused > c.r.len(), "{reused} rows reused in 4 steps");
}

/// The mesh's bounding box and the edge of its smallest cell's volume (a length to scale
/// moves and radii by).
fn box_and_cell_size(mesh: &PolyMesh) -> ([f64; 3], [f64; 3], f64) {
    let b = mesh.bounds();
    let h = mesh.cell_volumes().iter().cloned().fold(f64::INFINITY, f64::min).cbrt();
    ([b.min.x, b.min.y, b.min.z], [b.max.x, b.max.y, b.max.z], h)
}
