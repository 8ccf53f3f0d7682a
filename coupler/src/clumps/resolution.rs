// SPDX-License-Identifier: GPL-3.0-or-later
//! `clumps.resolution`: the same particle built from more (or fewer) spheres, for measuring what
//! spheres per clump cost and buy. A template whose spheres are equal and either on a line (a
//! chain, the seed's cylinder) or equally spaced on a circle (a ring, the seed's torus and
//! hexagon) is rebuilt with round(n x factor) spheres of the same radius: a line keeps its end
//! spheres (the same length end to end), a ring its circle (the same ring radius and plane). More
//! spheres overlap more; fewer must still touch (a clump in pieces is refused), so a template of
//! touching spheres cannot lose any. Other shapes (the square of 2 x 2 and the triangle, also
//! rings of 4 and 3 but not of the ring's family; free-form templates) are refused by name.

use std::f64::consts::PI;

use super::template::{ClumpTemplate, TemplateError, TemplateSphere};

/// Relative tolerance of the shape recognition: templates written with 17 digits or generated
/// land within ~1e-15; a file of 9 digits within ~1e-9.
const SHAPE_TOL: f64 = 1e-7;

#[derive(Debug, thiserror::Error)]
pub enum ResolutionError {
    #[error("expected a factor > 0 (the spheres per clump are multiplied by it), got {0}")]
    Factor(f64),
    #[error("{0}: not a line or a ring of equal spheres, so it has no rebuild with other sphere counts")]
    NoFamily(String),
    #[error("{what}: {n} spheres would leave gaps (neighbour centre distance {spacing:.4} diameters > 1): the clump would fall apart")]
    Gaps { what: String, n: usize, spacing: f64 },
    #[error("{0}: a rebuild needs at least {1} spheres")]
    TooFew(String, usize),
    #[error(transparent)]
    Template(#[from] TemplateError),
}

/// The shape families a template can be rebuilt in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Family {
    /// End centres a and b.
    Line { a: [f64; 3], b: [f64; 3] },
    /// Centre c, in-plane unit vectors u (towards the first sphere) and w, radius of the circle.
    Ring { c: [f64; 3], u: [f64; 3], w: [f64; 3], radius: f64 },
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
fn scaled(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn family(t: &ClumpTemplate) -> Option<Family> {
    let s = &t.spheres;
    let r = s.first()?.r;
    if s.len() < 2 || s.iter().any(|p| (p.r - r).abs() > SHAPE_TOL * r) {
        return None;
    }
    let n = s.len();
    let c = scaled(s.iter().fold([0.0; 3], |acc, p| add(acc, p.x)), 1.0 / n as f64);
    // a line: the two centres farthest apart, every other centre on the segment between
    let (mut ia, mut ib, mut best) = (0, 0, -1.0);
    for i in 0..n {
        for j in i + 1..n {
            let d = norm(sub(s[i].x, s[j].x));
            if d > best {
                (ia, ib, best) = (i, j, d);
            }
        }
    }
    let (a, b) = (s[ia].x, s[ib].x);
    let axis = scaled(sub(b, a), 1.0 / best);
    if s.iter().all(|p| norm(cross(sub(p.x, a), axis)) <= SHAPE_TOL * best) {
        return Some(Family::Line { a, b });
    }
    // a ring: every centre at one distance from the centroid, in one plane, equally spaced; at
    // least 5, because 3 and 4 are also the triangle and the square (2 x 2), whose family is not
    // the ring's
    let radius = norm(sub(s[0].x, c));
    if n < 5 || radius <= 0.0 || s.iter().any(|p| (norm(sub(p.x, c)) - radius).abs() > SHAPE_TOL * radius) {
        return None;
    }
    let u = scaled(sub(s[0].x, c), 1.0 / radius);
    let normal = s.iter().map(|p| cross(u, sub(p.x, c))).max_by(|x, y| norm(*x).total_cmp(&norm(*y)))?;
    let normal = scaled(normal, 1.0 / norm(normal));
    let w = cross(normal, u);
    let mut angles: Vec<f64> = s
        .iter()
        .map(|p| {
            let d = sub(p.x, c);
            if dot(d, normal).abs() > SHAPE_TOL * radius {
                f64::NAN
            } else {
                dot(d, w).atan2(dot(d, u)).rem_euclid(2.0 * PI)
            }
        })
        .collect();
    if angles.iter().any(|a| a.is_nan()) {
        return None;
    }
    angles.sort_by(f64::total_cmp);
    let step = 2.0 * PI / n as f64;
    if angles.iter().enumerate().any(|(k, a)| (a - k as f64 * step).abs() > SHAPE_TOL * 2.0 * PI) {
        return None;
    }
    Some(Family::Ring { c, u, w, radius })
}

/// The number of spheres `factor` asks for (at least 2).
pub fn spheres_for(n: usize, factor: f64) -> usize {
    ((n as f64 * factor).round() as usize).max(2)
}

/// `t` rebuilt with `spheres_for(len, factor)` spheres of its radius (see the module).
pub fn rebuild(t: &ClumpTemplate, factor: f64, what: &str) -> Result<ClumpTemplate, ResolutionError> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(ResolutionError::Factor(factor));
    }
    let fam = family(t).ok_or_else(|| ResolutionError::NoFamily(what.to_string()))?;
    let r = t.spheres[0].r;
    let n = spheres_for(t.len(), factor);
    let (centres, pitch) = match fam {
        Family::Line { a, b } => {
            let d = sub(b, a);
            ((0..n).map(|k| add(a, scaled(d, k as f64 / (n - 1) as f64))).collect::<Vec<_>>(), norm(d) / (n - 1) as f64)
        }
        Family::Ring { c, u, w, radius } => {
            if n < 3 {
                return Err(ResolutionError::TooFew(what.to_string(), 3));
            }
            let centres = (0..n)
                .map(|k| {
                    let t = 2.0 * PI * k as f64 / n as f64;
                    add(c, add(scaled(u, radius * t.cos()), scaled(w, radius * t.sin())))
                })
                .collect();
            (centres, 2.0 * radius * (PI / n as f64).sin())
        }
    };
    let spacing = pitch / (2.0 * r);
    if spacing > 1.0 + super::template::TOUCH_TOL {
        return Err(ResolutionError::Gaps { what: what.to_string(), n, spacing });
    }
    let spheres = centres.into_iter().map(|x| TemplateSphere { x, r }).collect();
    Ok(ClumpTemplate::from_spheres(spheres, &format!("{what} rebuilt with {n} spheres (clumps.resolution = {factor})"))?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clumps::shapes::{generate, Shape};
    use crate::clumps::ClumpProperties;

    #[test]
    fn a_torus_keeps_its_circle_and_a_chain_its_end_spheres() {
        let torus = generate(Shape::Torus { n: 12 }, 1.5e-3, 1.0).unwrap();
        let ring = |t: &ClumpTemplate| norm(t.spheres[0].x);
        let finer = rebuild(&torus, 2.0, "torus").unwrap();
        assert_eq!(finer.len(), 24);
        assert!((ring(&finer) / ring(&torus) - 1.0).abs() < 1e-12);
        assert!(finer.spheres.iter().all(|s| (norm(s.x) / ring(&torus) - 1.0).abs() < 1e-12 && s.x[2].abs() < 1e-15 && s.r == 1.5e-3));
        // a ring of 24 overlapping spheres holds more than 12 touching ones, less than twice
        let (v12, v24) = (ClumpProperties::of(&torus).volume, ClumpProperties::of(&finer).volume);
        assert!(v24 > v12 && v24 < 2.0 * v12, "{v12} {v24}");

        let chain = generate(Shape::Cylinder { n: 4 }, 1.5e-3, 1.0).unwrap();
        let longer = rebuild(&chain, 1.5, "cylinder").unwrap();
        assert_eq!(longer.len(), 6);
        let ends = |t: &ClumpTemplate| t.spheres.iter().map(|s| s.x[2]).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| (lo.min(z), hi.max(z)));
        assert_eq!(ends(&longer), ends(&chain));
        // the same factor back is the same clump
        let back = rebuild(&longer, 4.0 / 6.0, "cylinder").unwrap();
        for (a, b) in back.spheres.iter().zip(&chain.spheres) {
            assert!(norm(sub(a.x, b.x)) < 1e-15);
        }
    }

    #[test]
    fn gaps_other_shapes_and_bad_factors_are_refused() {
        let torus = generate(Shape::Torus { n: 12 }, 1.5e-3, 1.0).unwrap();
        assert!(matches!(rebuild(&torus, 0.5, "t"), Err(ResolutionError::Gaps { n: 6, .. })));
        assert!(matches!(rebuild(&torus, 0.0, "t"), Err(ResolutionError::Factor(_))));
        assert!(matches!(rebuild(&torus, f64::NAN, "t"), Err(ResolutionError::Factor(_))));
        let square = generate(Shape::Square, 1.5e-3, 1.0).unwrap();
        assert!(matches!(rebuild(&square, 2.0, "square"), Err(ResolutionError::NoFamily(_))));
        // the hexagon is a ring of 6
        let hexagon = generate(Shape::Hexagon, 1.5e-3, 1.0).unwrap();
        assert_eq!(rebuild(&hexagon, 2.0, "hexagon").unwrap().len(), 12);
        // a factor of 1 rebuilds the same spheres (in either direction round the ring)
        let same = rebuild(&torus, 1.0, "t").unwrap();
        assert!(same.spheres.iter().all(|a| torus.spheres.iter().any(|b| norm(sub(a.x, b.x)) < 1e-15)));
    }
}
