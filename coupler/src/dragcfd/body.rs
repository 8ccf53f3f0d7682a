// SPDX-License-Identifier: GPL-3.0-or-later
//! The particle of one CFD case: a clump template turned so that the flow direction (given in
//! the template frame) becomes the CFD's +x, scaled to sphere diameter 1, centred on its
//! centroid; and its surface as a multi-solid ASCII STL, one solid per sphere.
//!
//! One closed solid per sphere (not the union's surface) because snappyHexMesh meshes
//! overlapping closed spheres exactly as it meshes their union (../shared/facts/openfoam.md),
//! and because each solid becomes its own wall patch: one `forces` object per sphere gives the
//! per-sphere drag the multi-sphere model is about.

use std::f64::consts::PI;
use std::fmt::Write as _;

use nalgebra::{Rotation3, Unit, Vector3};

use crate::clumps::{ClumpProperties, ClumpTemplate};

/// A direction in the template frame, from a word: axis letters summed (`x`, `z`, `xz`, `-y`)
/// or three numbers `a,b,c`.
#[derive(Debug, Clone, PartialEq)]
pub struct Orientation {
    /// The word it was given as (names the case).
    pub label: String,
    /// Unit flow direction in the template frame.
    pub dir: Unit<Vector3<f64>>,
}

#[derive(Debug, thiserror::Error)]
#[error("orientation '{word}': {msg} (expected axis letters such as x, z, xz, -y, or three numbers a,b,c)")]
pub struct OrientationError {
    pub word: String,
    pub msg: String,
}

impl std::str::FromStr for Orientation {
    type Err = OrientationError;
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        let bad = |msg: &str| OrientationError { word: word.into(), msg: msg.into() };
        let v = if word.contains(',') {
            let parts: Vec<f64> = word.split(',').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad("not three numbers"))?;
            match parts[..] {
                [a, b, c] if a.is_finite() && b.is_finite() && c.is_finite() => Vector3::new(a, b, c),
                _ => return Err(bad("not three finite numbers")),
            }
        } else {
            let mut v = Vector3::zeros();
            let mut sign = 1.0;
            for ch in word.chars() {
                match ch {
                    '-' => sign = -1.0,
                    '+' => sign = 1.0,
                    'x' | 'y' | 'z' => {
                        v[(ch as u8 - b'x') as usize] += sign;
                        sign = 1.0;
                    }
                    _ => return Err(bad(&format!("unexpected character '{ch}'"))),
                }
            }
            v
        };
        if v.norm() == 0.0 {
            return Err(bad("the direction is zero"));
        }
        Ok(Orientation { label: word.to_string(), dir: Unit::new_normalize(v) })
    }
}

/// The particle as placed in the CFD domain.
#[derive(Debug, Clone)]
pub struct PlacedBody {
    /// Sphere centres (CFD frame, sphere-diameter units, centroid at the origin) and radii.
    pub centres: Vec<[f64; 3]>,
    pub radii: Vec<f64>,
    /// Template frame -> CFD frame (flow direction -> +x).
    pub rotation: Rotation3<f64>,
    /// Length scale applied: CFD length = template length * scale.
    pub scale: f64,
    /// Volume-equivalent diameter in CFD units.
    pub d_v: f64,
    /// Largest sphere diameter in CFD units (1).
    pub d_s: f64,
    /// Largest distance between two surface points (the clump's extent), CFD units.
    pub extent: f64,
}

/// Rotation taking `dir` to +x (the identity when it is +x, a half turn about z when -x).
pub fn rotation_to_x(dir: &Unit<Vector3<f64>>) -> Rotation3<f64> {
    Rotation3::rotation_between(dir.as_ref(), &Vector3::x()).unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::z_axis(), PI))
}

/// Places `t` for flow along `dir` (template frame): largest sphere diameter 1, union centroid
/// at the origin.
pub fn place(t: &ClumpTemplate, p: &ClumpProperties, dir: &Unit<Vector3<f64>>) -> PlacedBody {
    let rotation = rotation_to_x(dir);
    let d_max = t.spheres.iter().map(|s| 2.0 * s.r).fold(0.0, f64::max);
    let scale = 1.0 / d_max;
    let c = Vector3::from(p.centroid);
    let centres: Vec<[f64; 3]> = t.spheres.iter().map(|s| (rotation * ((Vector3::from(s.x) - c) * scale)).into()).collect();
    let radii: Vec<f64> = t.spheres.iter().map(|s| s.r * scale).collect();
    let mut extent: f64 = 0.0;
    for (i, a) in centres.iter().enumerate() {
        for (j, b) in centres.iter().enumerate().skip(i) {
            let d = (Vector3::from(*a) - Vector3::from(*b)).norm();
            extent = extent.max(d + radii[i] + radii[j]);
        }
    }
    PlacedBody { centres, radii, rotation, scale, d_v: p.d_v * scale, d_s: 1.0, extent }
}

/// Patch name of sphere `i` (the STL solid and the wall patch).
pub fn sphere_patch(i: usize) -> String {
    format!("sphere{i}")
}

/// Icosphere subdivisions for facets no longer than `max_edge` on a sphere of radius `r`.
/// The icosahedron's edge is 1.05 r; each subdivision halves it.
pub fn subdivisions_for(r: f64, max_edge: f64) -> u32 {
    let mut n = 0;
    let mut edge = 1.0515 * r;
    while edge > max_edge && n < 7 {
        edge *= 0.5;
        n += 1;
    }
    n
}

/// Unit icosphere: vertices and triangles (outward, counter-clockwise seen from outside).
fn icosphere(subdivisions: u32) -> (Vec<Vector3<f64>>, Vec<[usize; 3]>) {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Vector3<f64>> = [
        (-1.0, g, 0.0), (1.0, g, 0.0), (-1.0, -g, 0.0), (1.0, -g, 0.0),
        (0.0, -1.0, g), (0.0, 1.0, g), (0.0, -1.0, -g), (0.0, 1.0, -g),
        (g, 0.0, -1.0), (g, 0.0, 1.0), (-g, 0.0, -1.0), (-g, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vector3::new(x, y, z).normalize())
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid = std::collections::HashMap::new();
        let mut midpoint = |a: usize, b: usize, v: &mut Vec<Vector3<f64>>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) * 0.5).normalize());
                v.len() - 1
            })
        };
        let mut next = Vec::with_capacity(f.len() * 4);
        for [a, b, c] in f {
            let ab = midpoint(a, b, &mut v);
            let bc = midpoint(b, c, &mut v);
            let ca = midpoint(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    (v, f)
}

/// The body as an ASCII STL with one solid per sphere (named by [`sphere_patch`]), facets no
/// longer than `max_edge` (CFD units).
pub fn stl(body: &PlacedBody, max_edge: f64) -> String {
    let mut out = String::new();
    for (i, (c, r)) in body.centres.iter().zip(&body.radii).enumerate() {
        let (v, f) = icosphere(subdivisions_for(*r, max_edge));
        let c = Vector3::from(*c);
        let name = sphere_patch(i);
        let _ = writeln!(out, "solid {name}");
        for [a, b, d] in f {
            let (pa, pb, pd) = (c + v[a] * *r, c + v[b] * *r, c + v[d] * *r);
            let n = (pb - pa).cross(&(pd - pa)).normalize();
            let _ = writeln!(out, "  facet normal {:e} {:e} {:e}\n    outer loop", n.x, n.y, n.z);
            for p in [pa, pb, pd] {
                let _ = writeln!(out, "      vertex {:.12e} {:.12e} {:.12e}", p.x, p.y, p.z);
            }
            let _ = writeln!(out, "    endloop\n  endfacet");
        }
        let _ = writeln!(out, "endsolid {name}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clumps::shapes::{generate, Shape};

    #[test]
    fn orientation_words() {
        let o: Orientation = "xz".parse().unwrap();
        assert!((o.dir.x - 0.5f64.sqrt()).abs() < 1e-15 && o.dir.y == 0.0);
        let o: Orientation = "-y".parse().unwrap();
        assert_eq!(o.dir.y, -1.0);
        let o: Orientation = "1,2,2".parse().unwrap();
        assert!((o.dir.z - 2.0 / 3.0).abs() < 1e-15);
        assert!("q".parse::<Orientation>().unwrap_err().to_string().contains("unexpected character 'q'"));
        assert!("x-x".parse::<Orientation>().unwrap_err().to_string().contains("zero"));
    }

    #[test]
    fn placed_chain_lies_along_the_flow_when_asked() {
        let t = generate(Shape::Chain { n: 2 }, 1.5e-3, 1.0).unwrap();
        let p = ClumpProperties::of(&t);
        let b = place(&t, &p, &"z".parse::<Orientation>().unwrap().dir);
        // Chain axis z -> flow x: the spheres sit at x = -0.5 and +0.5 (diameter 1).
        let xs: Vec<f64> = b.centres.iter().map(|c| c[0]).collect();
        assert!((xs[0] + 0.5).abs() < 1e-12 && (xs[1] - 0.5).abs() < 1e-12, "{xs:?}");
        assert!((b.extent - 2.0).abs() < 1e-12);
        assert!((b.radii[0] - 0.5).abs() < 1e-15);
        // d_v of two touching spheres: 2^(1/3) d.
        assert!((b.d_v - 2f64.cbrt()).abs() < 1e-9, "{}", b.d_v);
    }

    #[test]
    fn icosphere_is_closed_and_outward() {
        let (v, f) = icosphere(3);
        assert_eq!(f.len(), 20 * 64);
        // Euler: V - E + F = 2 with E = 3F/2.
        assert_eq!(v.len() as i64 - (3 * f.len() / 2) as i64 + f.len() as i64, 2);
        // Divergence theorem: volume from outward facets is positive and near 4/3 pi.
        let vol: f64 = f.iter().map(|&[a, b, c]| v[a].dot(&v[b].cross(&v[c])) / 6.0).sum();
        assert!(vol > 0.99 * 4.0 / 3.0 * PI && vol < 4.0 / 3.0 * PI, "{vol}");
    }
}
