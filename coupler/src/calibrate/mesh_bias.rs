// SPDX-License-Identifier: GPL-3.0-or-later
//! The dataset's own mesh error, taken out before fitting: every case of a dataset is meshed
//! at the same surface cells per sphere diameter, so the lone sphere's Cd over the sphere curve
//! at a Reynolds number, b(Re), measures what that mesh adds to a sphere's drag there (at d/16
//! on this project's mesher: +0.5 % at Re 1, +1.9 % at Re 100, +7.8 % at Re 300, where the
//! boundary layer gets thin). Each sphere's drag in a clump is divided by b at the sphere's own
//! Re (interpolated linearly in log Re between the lone-sphere rows, held constant beyond them),
//! and the clump's Cd by the drag-weighted mean of its spheres' b. A first-order correction: a
//! shaded sphere's boundary layer differs from a lone one's.

use super::sample::Sample;
use crate::clumps::drag::SphereCurve;
use crate::dragcfd::Row;

/// The lone sphere measures one mesh and one solver's error: refuses rows that mix surface
/// cells per diameter, layers or solvers (a transient Re 300 row beside a steady one would be
/// corrected by whichever lone sphere came first). Says which mixes, with their counts.
pub fn one_numerics(rows: &[Row]) -> Result<(), String> {
    let mut kinds: Vec<((u32, u32, &str), usize)> = Vec::new();
    for r in rows {
        let k = (r.cells_per_d, r.layers, r.solver.as_str());
        match kinds.iter_mut().find(|(x, _)| *x == k) {
            Some((_, n)) => *n += 1,
            None => kinds.push((k, 1)),
        }
    }
    if kinds.len() <= 1 {
        return Ok(());
    }
    let list: Vec<String> = kinds.iter().map(|((c, l, s), n)| format!("d/{c} with {l} layers, {s}: {n} row{}", if *n == 1 { "" } else { "s" })).collect();
    Err(format!("--mesh-bias divides out the error of one mesh and solver measured on the lone sphere, but the rows mix {}; fit them apart (separate datasets, or --re-min/--re-max) or leave out --mesh-bias", list.join("; ")))
}

/// (Re, b) of the lone-sphere samples, by Re; empty when the dataset has none.
pub fn sphere_bias(samples: &[Sample], curve: SphereCurve) -> Vec<(f64, f64)> {
    let mut b: Vec<(f64, f64)> = samples.iter().filter(|s| s.spheres.len() == 1 && s.re > 0.0).map(|s| (s.re, s.cd_ref / curve_cd(curve, s.re))).collect();
    b.sort_by(|x, y| x.0.total_cmp(&y.0));
    b.dedup_by(|x, y| x.0 == y.0);
    b
}

/// The curve's Cd at `re` > 0 (the curves give Cd Re, finite at 0).
fn curve_cd(curve: SphereCurve, re: f64) -> f64 {
    curve.cd_re(re) / re
}

/// b at `re` from `table` (linear in log Re, constant beyond its ends); 1 for an empty table.
pub fn bias_at(table: &[(f64, f64)], re: f64) -> f64 {
    let (Some(first), Some(last)) = (table.first(), table.last()) else { return 1.0 };
    if re <= first.0 {
        return first.1;
    }
    if re >= last.0 {
        return last.1;
    }
    let k = table.partition_point(|(r, _)| *r <= re);
    let ((r0, b0), (r1, b1)) = (table[k - 1], table[k]);
    let t = (re.ln() - r0.ln()) / (r1.ln() - r0.ln());
    b0 + t * (b1 - b0)
}

/// Divides each sample's sphere drags by b at their Re and its clump Cd by their drag-weighted
/// mean b (`Sample::re` is on d_v; a sphere's Re is re d / d_v).
pub fn correct(samples: &mut [Sample], table: &[(f64, f64)]) {
    for s in samples.iter_mut() {
        let d_v = s.clump.d_v;
        let (mut raw, mut fixed) = (0.0, 0.0);
        for (cd, sp) in s.sphere_cd_ref.iter_mut().zip(&s.spheres) {
            let b = bias_at(table, s.re * sp.d / d_v);
            let f = *cd * sp.d * sp.d;
            raw += f;
            fixed += f / b;
            *cd /= b;
        }
        if raw != 0.0 {
            s.cd_ref *= fixed / raw;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_of_several_meshes_or_solvers_are_refused_with_their_counts() {
        use crate::dragcfd::dataset::tests::row;
        let steady = vec![row("sphere", 300.0), row("chain2", 300.0)];
        assert_eq!(one_numerics(&steady), Ok(()));
        let mut mixed = steady.clone();
        mixed.push(crate::dragcfd::Row { solver: "transient-laminar".into(), ..row("sphere", 300.0) });
        mixed.push(crate::dragcfd::Row { cells_per_d: 32, ..row("sphere", 300.0) });
        let e = one_numerics(&mixed).unwrap_err();
        assert!(e.contains("d/16 with 3 layers, steady-laminar: 2 rows") && e.contains("transient-laminar: 1 row;") && e.contains("d/32"), "{e}");
    }

    #[test]
    fn bias_is_interpolated_in_log_re_and_held_beyond_the_ends() {
        let t = [(1.0, 1.0), (100.0, 1.1)];
        assert_eq!(bias_at(&t, 0.1), 1.0);
        assert_eq!(bias_at(&t, 1000.0), 1.1);
        assert!((bias_at(&t, 10.0) - 1.05).abs() < 1e-12);
        assert_eq!(bias_at(&[], 5.0), 1.0);
    }

    /// After the correction the lone sphere lies on the curve, and a chain's spheres (at their
    /// own Re, below the clump's) are divided by the bias there.
    #[test]
    fn the_lone_sphere_comes_out_on_the_curve() {
        use crate::dragcfd::ShapeSpec;
        use nalgebra::{Unit, Vector3};
        let curve = SphereCurve::Clift;
        let base = std::path::Path::new(".");
        let (sphere, chain) = (ShapeSpec::parse("sphere", base).unwrap(), ShapeSpec::parse("chain2", base).unwrap());
        let z = Unit::new_normalize(Vector3::z());
        // Clift's Cd at Re 1 and 100 by its published formulas (Clift, Grace & Weber Table 5.2):
        // 24/Re (1 + 0.1315 Re^(0.82 - 0.05 log10 Re)) for 0.01 < Re <= 20,
        // 24/Re (1 + 0.1935 Re^0.6305) for 20 <= Re <= 260.
        let clift = |re: f64| if re <= 20.0 { 24.0 / re * (1.0 + 0.1315 * re.powf(0.82 - 0.05 * re.log10())) } else { 24.0 / re * (1.0 + 0.1935 * re.powf(0.6305)) };
        let lone = |re: f64, b: f64| Sample::new(&sphere, "z", &z, re, b * clift(re), vec![b * clift(re)]);
        let mut samples = vec![lone(1.0, 1.01), lone(100.0, 1.05), Sample::new(&chain, "z", &z, 100.0, 0.9, vec![1.2, 0.4])];
        let table = sphere_bias(&samples, curve);
        assert_eq!(table.len(), 2);
        correct(&mut samples, &table);
        for s in &samples[..2] {
            assert!((s.cd_ref / clift(s.re) - 1.0).abs() < 1e-9, "{}", s.cd_ref);
        }
        let (d_v, d) = (samples[2].clump.d_v, samples[2].spheres[0].d);
        assert!(d < d_v);
        let b = bias_at(&table, 100.0 * d / d_v);
        assert!((1.01..1.05).contains(&b), "{b}");
        assert!((samples[2].sphere_cd_ref[0] - 1.2 / b).abs() < 1e-12 && (samples[2].sphere_cd_ref[1] - 0.4 / b).abs() < 1e-12);
        // Both spheres have the same Re: the clump is divided by the same b.
        assert!((samples[2].cd_ref - 0.9 / b).abs() < 1e-12);
    }
}
