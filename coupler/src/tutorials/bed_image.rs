// SPDX-License-Identifier: GPL-3.0-or-later
//! The time-averaged 2D particle distribution of a pseudo-2D bed: the seed's measure for its
//! torus bed (photographs through the front wall, averaged over time). Per pixel of the x-z
//! plane, the fraction of snapshots in which the projected disc of some sphere covers the
//! pixel's centre: 1 where particles always are (the packed annulus), 0 where none ever come,
//! in between where the bed moves (spout, fountain, bubbles). Projected through the whole
//! depth, as a camera sees the bed when the particles touch the front wall.

/// Sums one coverage mask per snapshot.
pub struct OccupancySum {
    x0: f64,
    z0: f64,
    pixel: f64,
    width: usize,
    height: usize,
    counts: Vec<u32>,
    mask: Vec<bool>,
    snapshots: usize,
}

/// The averaged image: row-major, row 0 at the bottom (z0).
#[derive(Debug, Clone, PartialEq)]
pub struct MeanImage {
    pub x0: f64,
    pub z0: f64,
    /// Pixel edge, m.
    pub pixel: f64,
    pub width: usize,
    pub height: usize,
    /// Fraction of snapshots each pixel was covered in, [0, 1].
    pub fraction: Vec<f64>,
    pub snapshots: usize,
}

impl OccupancySum {
    /// Pixels of edge `pixel` over `x_range` x `z_range`.
    pub fn new(x_range: (f64, f64), z_range: (f64, f64), pixel: f64) -> OccupancySum {
        let width = (((x_range.1 - x_range.0) / pixel).round() as usize).max(1);
        let height = (((z_range.1 - z_range.0) / pixel).round() as usize).max(1);
        OccupancySum { x0: x_range.0, z0: z_range.0, pixel, width, height, counts: vec![0; width * height], mask: vec![false; width * height], snapshots: 0 }
    }

    /// One snapshot: sphere centres and radii.
    pub fn add(&mut self, x: &[[f64; 3]], radius: &[f64]) {
        self.mask.iter_mut().for_each(|m| *m = false);
        let p = self.pixel;
        for (c, r) in x.iter().zip(radius) {
            // pixel centres (i + 1/2) p within r of the centre
            let (cx, cz) = ((c[0] - self.x0) / p, (c[2] - self.z0) / p);
            let rp = r / p;
            let i0 = (cx - rp - 0.5).ceil().max(0.0) as usize;
            let i1 = ((cx + rp - 0.5).floor() + 1.0).clamp(0.0, self.width as f64) as usize;
            let j0 = (cz - rp - 0.5).ceil().max(0.0) as usize;
            let j1 = ((cz + rp - 0.5).floor() + 1.0).clamp(0.0, self.height as f64) as usize;
            for j in j0..j1 {
                let dz = j as f64 + 0.5 - cz;
                for i in i0..i1 {
                    let dx = i as f64 + 0.5 - cx;
                    if dx * dx + dz * dz <= rp * rp {
                        self.mask[j * self.width + i] = true;
                    }
                }
            }
        }
        for (n, m) in self.counts.iter_mut().zip(&self.mask) {
            *n += u32::from(*m);
        }
        self.snapshots += 1;
    }

    pub fn image(&self) -> MeanImage {
        let s = self.snapshots.max(1) as f64;
        MeanImage {
            x0: self.x0,
            z0: self.z0,
            pixel: self.pixel,
            width: self.width,
            height: self.height,
            fraction: self.counts.iter().map(|n| *n as f64 / s).collect(),
            snapshots: self.snapshots,
        }
    }
}

impl MeanImage {
    /// Per row (bottom up): the row centre's z and the row's mean coverage across the width.
    pub fn row_means(&self) -> Vec<(f64, f64)> {
        (0..self.height)
            .map(|j| {
                let row = &self.fraction[j * self.width..(j + 1) * self.width];
                (self.z0 + (j as f64 + 0.5) * self.pixel, row.iter().sum::<f64>() / self.width as f64)
            })
            .collect()
    }

    /// The highest row whose mean coverage reaches `level` (e.g. 0.5: the bed's surface; 0.05:
    /// where the fountain stops), None when no row does.
    pub fn height_at(&self, level: f64) -> Option<f64> {
        self.row_means().into_iter().filter(|(_, m)| *m >= level).map(|(z, _)| z).last()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resting_disc_covers_its_area_and_a_disc_seen_half_the_time_half_as_often() {
        let mut s = OccupancySum::new((0.0, 0.02), (0.0, 0.02), 1e-4);
        let r = 3e-3;
        s.add(&[[0.01, 0.005, 0.01]], &[r]);
        let covered: f64 = s.image().fraction.iter().sum::<f64>() * 1e-8;
        let area = std::f64::consts::PI * r * r;
        // pixel-centre sampling of a disc 60 pixels across: error ~ perimeter x pixel / area / 4
        assert!((covered / area - 1.0).abs() < 0.01, "{covered} vs {area}");
        s.add(&[], &[]);
        let img = s.image();
        let centre = img.fraction[100 * img.width + 100];
        assert_eq!((centre, img.fraction[0], img.snapshots), (0.5, 0.0, 2));
    }

    #[test]
    fn discs_overlapping_in_projection_count_once_and_the_bed_height_is_the_top_full_row() {
        let mut s = OccupancySum::new((0.0, 0.01), (0.0, 0.01), 1e-3);
        // two spheres at the same x, z, different depth: one disc; plus a full bottom layer
        let mut x = vec![[0.0055, 0.002, 0.0055], [0.0055, 0.008, 0.0055]];
        x.extend((0..10).map(|i| [0.0005 + 1e-3 * i as f64, 0.01, 0.0005]));
        let r = vec![4e-4; x.len()];
        s.add(&x, &r);
        let img = s.image();
        assert_eq!(img.fraction[5 * img.width + 5], 1.0);
        assert!(img.fraction.iter().all(|f| *f == 0.0 || *f == 1.0));
        assert_eq!(img.row_means()[0].1, 1.0);
        assert_eq!(img.height_at(0.5), Some(0.0005));
        assert_eq!(img.height_at(0.1), Some(0.0055));
    }
}
