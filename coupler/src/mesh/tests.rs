// SPDX-License-Identifier: GPL-3.0-or-later
use std::path::PathBuf;

use super::field::{read_internal_scalar, read_internal_vector, read_patch_vector};
use super::*;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/mesh")
        .join(name)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Our geometry against OpenFOAM's `writeCellVolumes` / `writeCellCentres` output.
fn check_against_openfoam(case: &str) -> PolyMesh {
    let dir = fixture(case);
    let mesh = PolyMesh::read_case(&dir).unwrap();
    let v_ref = read_internal_scalar(&dir.join("constant/V")).unwrap();
    let c_ref = read_internal_vector(&dir.join("constant/C")).unwrap();
    assert_eq!(v_ref.len(), mesh.n_cells());
    assert_eq!(c_ref.len(), mesh.n_cells());
    let mut worst_v: f64 = 0.0;
    let mut worst_c: f64 = 0.0;
    let scale = mesh.bounds().diagonal();
    for c in 0..mesh.n_cells() {
        worst_v = worst_v.max(rel(mesh.cell_volumes()[c], v_ref[c]));
        worst_c = worst_c.max((mesh.cell_centres()[c] - c_ref[c]).norm() / scale);
    }
    eprintln!("{case}: worst rel V {worst_v:e}, C {worst_c:e}");
    assert!(
        worst_v < 1e-12,
        "{case}: worst relative volume difference {worst_v:e}"
    );
    assert!(
        worst_c < 1e-13,
        "{case}: worst centre difference / diagonal {worst_c:e}"
    );
    // Boundary values of C are the boundary face centres.
    for p in mesh.patches() {
        let fc = read_patch_vector(&dir.join("constant/C"), &p.name).unwrap();
        assert_eq!(fc.len(), p.n_faces, "patch {}", p.name);
        for (i, f) in p.faces().enumerate() {
            let d = (mesh.face_centres()[f] - fc[i]).norm() / scale;
            assert!(d < 1e-13, "{case} patch {} face {f}: {d:e}", p.name);
        }
    }
    mesh
}

#[test]
fn ascii_lshape_matches_openfoam() {
    let mesh = check_against_openfoam("lshape_ascii");
    assert_eq!(mesh.n_cells(), 58);
    let names: Vec<_> = mesh
        .patches()
        .iter()
        .map(|p| (p.name.as_str(), p.kind.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("lowerWall", "wall"),
            ("frontBack", "patch"),
            ("sides", "patch")
        ]
    );
    let total: usize = mesh.patches().iter().map(|p| p.n_faces).sum();
    assert_eq!(mesh.n_internal_faces() + total, mesh.n_faces());
    assert_eq!(
        mesh.patch("lowerWall").map(|p| p.n_faces),
        Some(2 * 4 + 2 * 3)
    );
}

#[test]
fn binary_distorted_matches_openfoam() {
    let mesh = check_against_openfoam("distorted_binary");
    assert_eq!(mesh.n_cells(), 7 * 6 * 5);
    assert!(mesh.points().len() == 8 * 7 * 6);
}

#[test]
fn cell_faces_are_consistent() {
    let mesh = PolyMesh::read_case(&fixture("lshape_ascii")).unwrap();
    let mut seen = vec![0u32; mesh.n_faces()];
    for c in 0..mesh.n_cells() {
        let faces = mesh.cell_faces(c);
        assert!(faces.len() >= 4);
        for &f in faces {
            let f = f as usize;
            assert!(
                mesh.owner()[f] as usize == c
                    || mesh.neighbour().get(f).map(|&n| n as usize) == Some(c)
            );
            seen[f] += 1;
        }
        // Closed cell: the outward area vectors sum to zero.
        let mut s = Vec3::zeros();
        for &f in faces {
            let a = mesh.face_areas()[f as usize];
            s += if mesh.owner()[f as usize] as usize == c {
                a
            } else {
                -a
            };
        }
        assert!(s.norm() < 1e-12 * mesh.cell_volumes()[c].powf(2.0 / 3.0));
    }
    for (f, &k) in seen.iter().enumerate() {
        assert_eq!(k, if f < mesh.n_internal_faces() { 2 } else { 1 });
    }
}

#[test]
fn bounds_of_lshape() {
    let mesh = PolyMesh::read_case(&fixture("lshape_ascii")).unwrap();
    let b = mesh.bounds();
    assert!((b.min - Vec3::new(0.0, 0.0, 0.0)).norm() < 1e-15);
    assert!((b.max - Vec3::new(0.02, 0.02, 0.011)).norm() < 1e-15);
}

#[test]
fn structured_box_geometry() {
    let m = PolyMesh::structured_box(
        Vec3::new(-1.0, 0.0, 2.0),
        Vec3::new(2.0, 3.0, 1.0),
        [4, 3, 5],
    )
    .unwrap();
    assert_eq!(m.n_cells(), 60);
    let v: f64 = m.cell_volumes().iter().sum();
    assert!(rel(v, 6.0) < 1e-14);
    // Cell 4*3*2 + 3*4 + 1 = (1,0,... ) numbering: x fastest.
    let c = m.cell_centres()[1 + 4 * (2 + 3 * 3)];
    assert!((c - Vec3::new(-1.0 + 0.75, 2.5, 2.0 + 0.7)).norm() < 1e-14);
}

#[test]
fn errors_name_the_file() {
    let tmp = std::env::temp_dir().join(format!("tandem-mesh-err-{}", std::process::id()));
    let pm = tmp.join("constant/polyMesh");
    std::fs::create_dir_all(&pm).unwrap();
    let src = fixture("distorted_binary/constant/polyMesh");
    for f in ["points", "faces", "owner", "neighbour", "boundary"] {
        std::fs::copy(src.join(f), pm.join(f)).unwrap();
    }
    // Missing file.
    std::fs::remove_file(pm.join("neighbour")).unwrap();
    let e = PolyMesh::read_case(&tmp).unwrap_err();
    assert!(
        matches!(e, MeshError::Io { .. }) && e.to_string().contains("neighbour"),
        "{e}"
    );
    std::fs::copy(src.join("neighbour"), pm.join("neighbour")).unwrap();
    // Truncated binary payload.
    let pts = std::fs::read(src.join("points")).unwrap();
    std::fs::write(pm.join("points"), &pts[..pts.len() - 100]).unwrap();
    let e = PolyMesh::read_case(&tmp).unwrap_err();
    assert!(
        matches!(e, MeshError::Parse { .. }) && e.to_string().contains("points"),
        "{e}"
    );
    std::fs::copy(src.join("points"), pm.join("points")).unwrap();
    // Boundary that does not cover all faces.
    let b = std::fs::read_to_string(src.join("boundary")).unwrap();
    std::fs::write(
        pm.join("boundary"),
        b.replacen("nFaces          ", "nFaces          1", 1),
    )
    .unwrap();
    let e = PolyMesh::read_case(&tmp).unwrap_err();
    assert!(matches!(e, MeshError::Inconsistent { .. }), "{e}");
    std::fs::remove_dir_all(&tmp).ok();
}

// ---------------------------------------------------------------- locator

fn arr(v: Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[test]
fn every_centre_locates_to_its_cell() {
    for case in ["lshape_ascii", "distorted_binary"] {
        let mesh = PolyMesh::read_case(&fixture(case)).unwrap();
        let loc = CellLocator::new(&mesh);
        for (c, x) in mesh.cell_centres().iter().enumerate() {
            assert_eq!(loc.locate(arr(*x)), Some(c), "{case} cell {c}");
            // From a far-away hint the walk (or its fallback) must still get there.
            assert_eq!(
                loc.locate_with_hint(arr(*x), Some(0)),
                Some(c),
                "{case} cell {c} hinted"
            );
        }
    }
}

#[test]
fn points_just_inside_and_outside_boundary_faces() {
    for case in ["lshape_ascii", "distorted_binary"] {
        let mesh = PolyMesh::read_case(&fixture(case)).unwrap();
        let loc = CellLocator::new(&mesh);
        for f in mesh.n_internal_faces()..mesh.n_faces() {
            let c = mesh.owner()[f] as usize;
            let n = mesh.face_areas()[f].normalize();
            let h = mesh.cell_volumes()[c].cbrt();
            let x = mesh.face_centres()[f];
            assert_eq!(
                loc.locate(arr(x - n * (1e-6 * h))),
                Some(c),
                "{case} face {f} inside"
            );
            assert_eq!(
                loc.locate(arr(x + n * (1e-6 * h))),
                None,
                "{case} face {f} outside"
            );
        }
        // Just either side of internal faces: owner side and neighbour side.
        for f in 0..mesh.n_internal_faces() {
            let (o, nb) = (mesh.owner()[f] as usize, mesh.neighbour()[f] as usize);
            let n = mesh.face_areas()[f].normalize();
            let h = mesh.cell_volumes()[o].cbrt();
            let x = mesh.face_centres()[f];
            assert_eq!(
                loc.locate(arr(x - n * (1e-6 * h))),
                Some(o),
                "{case} face {f} owner side"
            );
            assert_eq!(
                loc.locate(arr(x + n * (1e-6 * h))),
                Some(nb),
                "{case} face {f} neighbour side"
            );
        }
    }
}

#[test]
fn outside_bbox_and_in_hole_is_none() {
    let mesh = PolyMesh::read_case(&fixture("lshape_ascii")).unwrap();
    let loc = CellLocator::new(&mesh);
    assert_eq!(loc.locate([-0.001, 0.005, 0.005]), None);
    assert_eq!(loc.locate([0.01, 0.01, 0.5]), None);
    assert_eq!(loc.locate([f64::NAN, 0.0, 0.0]), None);
    // The missing quadrant of the L: inside the bounding box, outside the mesh.
    for p in [
        [0.015, 0.015, 0.005],
        [0.019, 0.019, 0.001],
        [0.0125, 0.0112, 0.009],
    ] {
        assert_eq!(loc.locate(p), None, "{p:?}");
        assert_eq!(loc.locate_with_hint(p, Some(3)), None, "{p:?} hinted");
    }
    // And the two legs next to it are found.
    assert!(loc.locate([0.015, 0.005, 0.005]).is_some());
    assert!(loc.locate([0.005, 0.015, 0.005]).is_some());
}

/// Deterministic pseudo-random numbers in [0,1) (no dev-dependency needed).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn random_points_in_graded_meshes_agree_with_brute_force() {
    for case in ["lshape_ascii", "distorted_binary"] {
        let mesh = PolyMesh::read_case(&fixture(case)).unwrap();
        let loc = CellLocator::new(&mesh);
        let b = mesh.bounds();
        let mut s = 12345u64;
        let (mut found, mut hinted_prev) = (0, None);
        for _ in 0..4000 {
            let p = [
                b.min.x + lcg(&mut s) * (b.max.x - b.min.x),
                b.min.y + lcg(&mut s) * (b.max.y - b.min.y),
                b.min.z + lcg(&mut s) * (b.max.z - b.min.z),
            ];
            let brute: Vec<usize> = (0..mesh.n_cells())
                .filter(|&c| loc.contains(p, c))
                .collect();
            let got = loc.locate(p);
            match got {
                Some(c) => {
                    assert!(brute.contains(&c), "{case} {p:?}: got {c}, brute {brute:?}");
                    found += 1;
                }
                None => assert!(brute.is_empty(), "{case} {p:?}: None but brute {brute:?}"),
            }
            let hinted = loc.locate_with_hint(p, hinted_prev);
            assert_eq!(hinted.is_some(), got.is_some());
            hinted_prev = hinted;
        }
        assert!(found > 1000, "{case}: only {found} inside");
    }
}

#[test]
fn structured_box_locate_matches_index_arithmetic() {
    let n = [13, 7, 5];
    let m = PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1.3, 0.7, 0.5), n).unwrap();
    let loc = CellLocator::new(&m);
    let mut s = 7u64;
    let mut cells = vec![None; 2000];
    let pts: Vec<[f64; 3]> = (0..2000)
        .map(|_| [lcg(&mut s) * 1.3, lcg(&mut s) * 0.7, lcg(&mut s) * 0.5])
        .collect();
    assert_eq!(loc.locate_many(&pts, &mut cells), 0);
    for (p, c) in pts.iter().zip(&cells) {
        let idx = |x: f64, h: f64, k: usize| ((x / h) as usize).min(k - 1);
        let expect =
            idx(p[0], 0.1, n[0]) + n[0] * (idx(p[1], 0.1, n[1]) + n[1] * idx(p[2], 0.1, n[2]));
        let c = c.unwrap();
        // Points within round-off of a cell face may go either way.
        assert!(c == expect || loc.contains(*p, c), "{p:?}: {c} vs {expect}");
    }
    let mut again = cells.clone();
    assert_eq!(loc.par_locate_many(&pts, &mut again), 0);
    assert_eq!(again, cells);
}

/// Timing on a 1e5-cell hex mesh; run with
/// `cargo test -p tandem --release --lib locate_speed -- --ignored --nocapture`.
#[test]
#[ignore]
fn locate_speed() {
    let m =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), [50, 50, 40]).unwrap();
    let loc = CellLocator::new(&m);
    let mut s = 99u64;
    let n = 200_000;
    let pts: Vec<[f64; 3]> = (0..n)
        .map(|_| [lcg(&mut s), lcg(&mut s), lcg(&mut s)])
        .collect();
    let mut cells = vec![None; n];
    let t = std::time::Instant::now();
    let lost = loc.locate_many(&pts, &mut cells);
    let cold = t.elapsed().as_secs_f64() / n as f64;
    assert_eq!(lost, 0);
    // Move each point by ~0.3 cell and relocate with hints.
    let moved: Vec<[f64; 3]> = pts
        .iter()
        .map(|p| [(p[0] + 0.006).min(0.999), p[1], (p[2] - 0.007).max(0.001)])
        .collect();
    let t = std::time::Instant::now();
    let lost = loc.locate_many(&moved, &mut cells);
    let hinted = t.elapsed().as_secs_f64() / n as f64;
    assert_eq!(lost, 0);
    // Same, with the particles in spatial order (as LIGGGHTS keeps them with atom_modify sort).
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| cells[i]);
    let mut sorted_cells: Vec<Option<usize>> = order.iter().map(|&i| cells[i]).collect();
    // Move back to the original positions, now in spatial order.
    let back: Vec<[f64; 3]> = order.iter().map(|&i| pts[i]).collect();
    let t = std::time::Instant::now();
    let lost = loc.locate_many(&back, &mut sorted_cells);
    let coherent = t.elapsed().as_secs_f64() / n as f64;
    assert_eq!(lost, 0);
    println!(
        "locate on {} cells: no hint {:.3} us, hint (random order) {:.3} us, hint (spatial order) {:.3} us",
        m.n_cells(),
        cold * 1e6,
        hinted * 1e6,
        coherent * 1e6
    );
}

#[test]
fn locator_builds_on_large_structured_grid() {
    // Regression: kiddo's immutable tree panicked on grid-aligned centres.
    let m =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(1.0, 1.0, 1.0), [30, 30, 30]).unwrap();
    let loc = CellLocator::new(&m);
    for c in (0..m.n_cells()).step_by(37) {
        assert_eq!(loc.locate(arr(m.cell_centres()[c])), Some(c));
    }
}

/// On a convex domain a point well beyond a boundary face is declared outside without the
/// search: the same answers as with the search, and as testing every cell, for points in and
/// around a tapered (slanted-wall) mesh, with and without hints.
#[test]
fn the_convex_shortcut_changes_no_answer() {
    let m = PolyMesh::structured_box(Vec3::new(-0.005, -0.005, 0.0), Vec3::new(0.01, 0.01, 0.02), [4, 4, 8]).unwrap();
    let mesh = m.with_points_mapped(|p| Vec3::new(p.x * (1.0 - 20.0 * p.z), p.y * (1.0 - 20.0 * p.z), p.z)).unwrap();
    let fast = CellLocator::new(&mesh);
    let slow = CellLocator::with_options(&mesh, LocatorOptions { convex_shortcut: false, ..Default::default() });
    assert!(fast.knows_outside() && !slow.knows_outside());
    let b = mesh.bounds();
    let mut s = 777u64;
    let (mut inside, mut outside, mut prev) = (0, 0, None);
    for _ in 0..4000 {
        // The bounding box and a margin: the slanted walls leave much of it outside the mesh.
        let p = [0, 1, 2].map(|k| {
            let (lo, hi) = ([b.min.x, b.min.y, b.min.z][k], [b.max.x, b.max.y, b.max.z][k]);
            lo - 0.1 * (hi - lo) + 1.2 * (hi - lo) * lcg(&mut s)
        });
        let brute: Vec<usize> = (0..mesh.n_cells()).filter(|&c| fast.contains(p, c)).collect();
        let got = fast.locate(p);
        assert_eq!(got, slow.locate(p), "{p:?}");
        assert_eq!(fast.locate_with_hint(p, prev), slow.locate_with_hint(p, prev), "{p:?} from {prev:?}");
        match got {
            Some(c) => {
                assert!(brute.contains(&c), "{p:?}: got {c}, brute {brute:?}");
                inside += 1;
            }
            None => {
                assert!(brute.is_empty(), "{p:?}: None but brute {brute:?}");
                outside += 1;
            }
        }
        prev = got.or(prev);
    }
    assert!(inside > 500 && outside > 500, "{inside} inside, {outside} outside");
}
