// SPDX-License-Identifier: GPL-3.0-or-later
//! The benches' scene: a 0.1 m box cut into 46^3 = 97,336 hex cells (2.17 mm), spheres of
//! d = 1 mm at deterministic pseudo-random positions (fixed-seed splitmix64, no rand crate),
//! water-like fluid. Shared by coupling_step (criterion) and scale (time and memory vs n).
#![allow(dead_code)]

use nalgebra::Vector3;
use tandem::case::CaseSpec;
use tandem::coupling::{FluidState, Particles};
use tandem::mesh::PolyMesh;

pub const BOX: f64 = 0.1;
pub const CELLS: usize = 46;
pub const RADIUS: f64 = 0.5e-3;
pub const MOVE: f64 = 0.1e-3;
pub const SIZES: [usize; 3] = [10_000, 100_000, 1_000_000];
pub const MODELS: [&str; 2] = ["centre", "divided"];

/// splitmix64 -> uniform [0, 1).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub fn spec(vf_model: &str) -> CaseSpec {
    toml::from_str(&format!(
        r#"
        [case]
        name = "bench"
        [fluid]
        case_dir = "."
        rho = 1000.0
        [dem]
        script = "x"
        [coupling]
        interval = 1
        end_time = 1.0
        momentum = "implicit"
        model_type = "B"
        [void_fraction]
        model = "{vf_model}"
        min = 0.3
        [[forces]]
        model = "DiFeliceDrag"
        "#
    ))
    .expect("bench case spec")
}

pub fn mesh() -> PolyMesh {
    PolyMesh::structured_box(Vector3::zeros(), Vector3::new(BOX, BOX, BOX), [CELLS; 3]).expect("box mesh")
}

/// Spheres A at random positions (kept MOVE + r inside the walls) and B = A moved by up to MOVE
/// per axis; velocities random, |v_i| < 0.05 m/s.
pub fn particle_sets(n: usize, seed: u64) -> (Particles, Particles) {
    let mut rng = Rng(seed);
    let lo = RADIUS + MOVE;
    let span = BOX - 2.0 * lo;
    let mut a = Particles::default();
    for i in 0..n {
        a.id.push(i as i32);
        a.radius.push(RADIUS);
        a.x.push([lo + span * rng.next(), lo + span * rng.next(), lo + span * rng.next()]);
        a.v.push([0.1 * (rng.next() - 0.5), 0.1 * (rng.next() - 0.5), 0.1 * (rng.next() - 0.5)]);
    }
    let mut b = a.clone();
    for x in b.x.iter_mut() {
        for xk in x.iter_mut() {
            *xk += MOVE * (2.0 * rng.next() - 1.0);
        }
    }
    (a, b)
}

/// Both sets with their rows in cell order (x fastest, as LIGGGHTS's periodic `atom_modify sort`
/// orders atoms by spatial bin): the same spheres and moves, only the row order differs.
pub fn sorted_by_cell((a, b): &(Particles, Particles)) -> (Particles, Particles) {
    let h = BOX / CELLS as f64;
    let bin = |x: f64| ((x / h) as usize).min(CELLS - 1);
    let key = |x: &[f64; 3]| bin(x[0]) + CELLS * (bin(x[1]) + CELLS * bin(x[2]));
    let mut order: Vec<usize> = (0..a.len()).collect();
    order.sort_by_key(|&i| key(&a.x[i]));
    let permute = |p: &Particles| Particles {
        id: order.iter().map(|&i| p.id[i]).collect(),
        radius: order.iter().map(|&i| p.radius[i]).collect(),
        x: order.iter().map(|&i| p.x[i]).collect(),
        v: order.iter().map(|&i| p.v[i]).collect(),
        ..Default::default()
    };
    (permute(a), permute(b))
}

pub fn fluid(n_cells: usize) -> FluidState {
    let mut rng = Rng(42);
    FluidState {
        u: (0..n_cells).map(|_| [0.2 * rng.next(), 0.1 * (rng.next() - 0.5), 0.5 + 0.1 * rng.next()]).collect(),
        nu: vec![1e-6; n_cells],
        p_kinematic: vec![0.0; n_cells],
        grad_p_kinematic: vec![],
        div_tau_kinematic: vec![],
    }
}

