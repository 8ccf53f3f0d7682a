// SPDX-License-Identifier: GPL-3.0-or-later
//! The quantities a case watches, one or more series.csv columns each.

use crate::case::Monitor;
use crate::coupling::{Coupling, Particles, StepStats};

/// Prefix of the force_magnitudes columns: `sum|F| <word> [N]`.
pub const FORCE_PREFIX: &str = "sum|F| ";

pub struct MonitorSet {
    list: Vec<Monitor>,
}

impl MonitorSet {
    pub fn new(list: &[Monitor]) -> MonitorSet {
        MonitorSet { list: list.to_vec() }
    }

    /// `coupling` names the listed forces (the force_magnitudes columns).
    pub fn columns(&self, coupling: &Coupling) -> Vec<String> {
        let mut c = Vec::new();
        for m in &self.list {
            match m {
                Monitor::ParticleCount => c.push("spheres [-]".into()),
                Monitor::ParticleMaxSpeed => c.push("v_max [m/s]".into()),
                Monitor::ParticleMeanVelocity => c.extend(xyz("v_mean", "m/s")),
                Monitor::ParticleMeanPosition => c.extend(xyz("x_mean", "m")),
                Monitor::FluidForceTotal => c.extend(xyz("fluid_force", "N")),
                Monitor::VoidFraction => {
                    c.push("eps_min [-]".into());
                    c.push("eps_mean [-]".into());
                    // before the lower bound: a clamped field cannot hide in eps_min
                    c.push("eps_min_unclamped [-]".into());
                    c.push("eps_clamped_cells [-]".into());
                }
                Monitor::ForceMagnitudes => {
                    c.extend(coupling.other_force_words().iter().map(|w| format!("{FORCE_PREFIX}{w} [N]")));
                    c.push(format!("{FORCE_PREFIX}drag [N]"));
                    c.push(format!("{FORCE_PREFIX}weight [N]"));
                }
            }
        }
        c
    }

    pub fn values(&self, p: &Particles, coupling: &Coupling, stats: &StepStats) -> Vec<f64> {
        let n = p.len();
        let sum3 = |a: &[[f64; 3]]| a.iter().fold([0.0; 3], |s, x| [s[0] + x[0], s[1] + x[1], s[2] + x[2]]);
        let mean3 = |a: &[[f64; 3]]| sum3(a).map(|v| if n > 0 { v / n as f64 } else { f64::NAN });
        let mut v = Vec::new();
        for m in &self.list {
            match m {
                Monitor::ParticleCount => v.push(n as f64),
                Monitor::ParticleMaxSpeed => v.push(p.v.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max)),
                Monitor::ParticleMeanVelocity => v.extend(mean3(&p.v)),
                Monitor::ParticleMeanPosition => v.extend(mean3(&p.x)),
                Monitor::FluidForceTotal => v.extend(sum3(coupling.particle_forces())),
                Monitor::VoidFraction => {
                    v.push(stats.eps_min);
                    v.push(stats.eps_mean);
                    v.push(stats.eps_min_unclamped);
                    v.push(stats.clamped as f64);
                }
                Monitor::ForceMagnitudes => match coupling.force_magnitudes(p) {
                    Some(m) => {
                        v.extend(m.others);
                        v.push(m.drag);
                        v.push(m.weight);
                    }
                    None => v.extend(std::iter::repeat(f64::NAN).take(coupling.other_force_words().len() + 2)),
                },
            }
        }
        v
    }
}

fn xyz(name: &str, unit: &str) -> [String; 3] {
    ["x", "y", "z"].map(|c| format!("{name}_{c} [{unit}]"))
}
