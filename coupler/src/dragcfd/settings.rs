// SPDX-License-Identifier: GPL-3.0-or-later
//! The numerical settings of a fixed-particle drag case, with the defaults measured on this
//! machine (../shared/facts/openfoam.md and docs/results/dragcfd.md), and the mesh plan they give.
//!
//! Units: lengths in sphere diameters d_s (the CFD case is built at d_s = 1), inflow U = 1 m/s,
//! rho = 1 (simpleFoam's kinematic pressure), nu = U d_v / Re.

/// How the flow is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowSolver {
    /// simpleFoam, steady, laminar: reliable below Re ~270 (a sphere's wake becomes unsteady).
    SteadyLaminar,
    /// pimpleFoam, laminar, from an impulsive start; the forces are time-averaged over the
    /// second part of the run ([`TransientSettings`]): for the unsteady wakes above Re ~270,
    /// where a steady solution is not what the flow does.
    TransientLaminar,
}

impl FlowSolver {
    /// The word in the dataset's `solver` column (part of a case's key).
    pub fn word(self) -> &'static str {
        match self {
            FlowSolver::SteadyLaminar => "steady-laminar",
            FlowSolver::TransientLaminar => "transient-laminar",
        }
    }

    /// The OpenFOAM application that solves it.
    pub fn application(self) -> &'static str {
        match self {
            FlowSolver::SteadyLaminar => "simpleFoam",
            FlowSolver::TransientLaminar => "pimpleFoam",
        }
    }
}

impl std::str::FromStr for FlowSolver {
    type Err = SettingsError;
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        match word {
            "steady" | "steady-laminar" => Ok(FlowSolver::SteadyLaminar),
            "transient" | "transient-laminar" => Ok(FlowSolver::TransientLaminar),
            _ => Err(SettingsError::Bad { what: "the solver", expected: "steady or transient", value: word.into() }),
        }
    }
}

/// The time-averaged (transient) run. Times are in body extents over the inflow speed, so a
/// larger body, whose wake sheds more slowly, runs as many shedding periods as a sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientSettings {
    /// Simulated time (a sphere's wake at Re 300 sheds every ~7.3 d/U: St 0.137, Johnson &
    /// Patel 1999).
    pub span: f64,
    /// The forces are averaged from this fraction of the span on (what comes before is the
    /// impulsive start and the wake's growth).
    pub average_from: f64,
    /// Largest Courant number (the time step adapts to it).
    pub max_courant: f64,
    /// The run counts as settled when the averages over the two halves of the averaging window
    /// differ by less than this fraction of the mean Cd.
    pub tolerance: f64,
}

impl Default for TransientSettings {
    fn default() -> Self {
        TransientSettings { span: 120.0, average_from: 0.5, max_courant: 0.8, tolerance: 0.01 }
    }
}

/// Mesh and solver settings of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSettings {
    /// Surface cells per sphere diameter (d_s / surface cell size); a power of two. Default 32
    /// for a lone sphere: within ~1 % of the standard curve at Re 1-300 (mesh table in the note).
    pub cells_per_diameter: u32,
    /// Prism layers on the spheres (3, relative to the surface cells).
    pub layers: u32,
    /// Domain width over the body's extent (32 at Re >= 0.3: the Re = 1 error falls ~ W^-1.9 and
    /// is ~1 % at 32; [`CaseSettings::domain_widths_low_re`] below).
    pub domain_widths: f64,
    /// Domain width over the extent below Re 0.3, where the slow decay of the Stokes disturbance
    /// makes the blockage larger (64).
    pub domain_widths_low_re: f64,
    /// Background (blockMesh) cells across the domain (at least; rounded up to an even number).
    pub background_cells: u32,
    /// Relative change of Cd (the window-averaged minus the current value, over the Cd of the
    /// standard curve at the case's Re) below which the run stops: 1e-4 (Cd settles long before
    /// the residuals, ../shared/facts/openfoam.md). Cd converges geometrically, so the error
    /// left is ~2x this (docs/results/dragcfd.md).
    pub cd_tolerance: f64,
    /// The averaging window of that stop, iterations.
    pub cd_window: u32,
    /// Iteration limit (a case that reaches it is flagged not converged in the dataset).
    pub max_iterations: u32,
    pub solver: FlowSolver,
    /// Used by [`FlowSolver::TransientLaminar`] only.
    pub transient: TransientSettings,
}

impl Default for CaseSettings {
    fn default() -> Self {
        CaseSettings {
            cells_per_diameter: 32,
            layers: 3,
            domain_widths: 32.0,
            domain_widths_low_re: 64.0,
            background_cells: 16,
            cd_tolerance: 1e-4,
            cd_window: 20,
            max_iterations: 3000,
            solver: FlowSolver::SteadyLaminar,
            transient: TransientSettings::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    #[error("{what} must be {expected}, got {value}")]
    Bad { what: &'static str, expected: &'static str, value: String },
}

impl CaseSettings {
    pub fn check(&self) -> Result<(), SettingsError> {
        let bad = |what, expected, value: String| Err(SettingsError::Bad { what, expected, value });
        if !self.cells_per_diameter.is_power_of_two() || self.cells_per_diameter < 2 {
            return bad("cells per diameter", "a power of two >= 2 (octree refinement halves cells)", self.cells_per_diameter.to_string());
        }
        #[allow(clippy::nonminimal_bool)] // written as the range wanted, NaN refused
        if !(self.domain_widths.is_finite() && self.domain_widths >= 4.0) || !(self.domain_widths_low_re.is_finite() && self.domain_widths_low_re >= 4.0) {
            return bad("the domain width", "at least 4 body extents", format!("{} / {}", self.domain_widths, self.domain_widths_low_re));
        }
        if self.background_cells < 2 {
            return bad("background cells", "at least 2", self.background_cells.to_string());
        }
        if !(self.cd_tolerance.is_finite() && self.cd_tolerance > 0.0) {
            return bad("the Cd tolerance", "a number > 0", self.cd_tolerance.to_string());
        }
        if self.max_iterations < self.cd_window + 20 {
            return bad("the iteration limit", "larger than the Cd window + 20", self.max_iterations.to_string());
        }
        let t = &self.transient;
        if !(t.span.is_finite() && t.span > 0.0) {
            return bad("the transient span", "a number of body extents / U > 0", t.span.to_string());
        }
        if !(t.average_from >= 0.0 && t.average_from < 1.0) {
            return bad("the start of the transient average", "a fraction of the span in [0, 1)", t.average_from.to_string());
        }
        if !(t.max_courant.is_finite() && t.max_courant > 0.0) {
            return bad("the largest Courant number", "a number > 0", t.max_courant.to_string());
        }
        if !(t.tolerance.is_finite() && t.tolerance > 0.0) {
            return bad("the transient tolerance", "a number > 0", t.tolerance.to_string());
        }
        Ok(())
    }

    /// Domain width over extent at this Reynolds number.
    pub fn widths_at(&self, re: f64) -> f64 {
        if re < 0.3 {
            self.domain_widths_low_re
        } else {
            self.domain_widths
        }
    }
}

/// The octree the settings give for one body: background cell `h0` = surface cell * 2^levels,
/// `cells` of them across a cube of width `width` centred on the body's centroid (an even number,
/// so the centroid sits on a background vertex), and distance bands per refinement level.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPlan {
    pub width: f64,
    pub cells: u32,
    pub h0: f64,
    /// Refinement level of the sphere surfaces.
    pub surface_level: u32,
    /// (distance from the surface, level), levels descending, distances ascending.
    pub bands: Vec<(f64, u32)>,
}

impl MeshPlan {
    /// `extent`: the body's largest size (CFD units, d_s = 1).
    pub fn new(s: &CaseSettings, extent: f64, re: f64) -> MeshPlan {
        let h_surface = 1.0 / s.cells_per_diameter as f64;
        let wanted = s.widths_at(re) * extent;
        let mut levels = 0;
        while h_surface * f64::from(1u32 << levels) * f64::from(s.background_cells) < wanted {
            levels += 1;
        }
        let h0 = h_surface * f64::from(1u32 << levels);
        let mut cells = (wanted / h0).ceil() as u32;
        cells += cells % 2;
        // The three finest bands are the measured recipe (0.15, 0.5, 1.5 d); each level's band
        // is also at least one parent cell wide, so that some parent cell centre (at most
        // sqrt(3)/2 of a parent cell from any surface point) falls in it and the refinement
        // reaches the surface from any background cell size.
        let recipe = [0.15, 0.5, 1.5];
        let mut bands = Vec::new();
        let mut reach: f64 = 0.0;
        for level in (1..=levels).rev() {
            let from_top = (levels - level) as usize;
            let parent = h0 / f64::from(1u32 << (level - 1));
            let r = reach.max(recipe.get(from_top).copied().unwrap_or(0.0)).max(parent);
            // snappyHexMesh wants distances strictly increasing: a level whose band is no
            // wider than the finer one's adds nothing (the grading between levels does it).
            if r > reach {
                bands.push((r, level));
            }
            reach = r;
        }
        MeshPlan { width: h0 * f64::from(cells), cells, h0, surface_level: levels, bands }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_plan_matches_the_measured_recipe() {
        let p = MeshPlan::new(&CaseSettings::default(), 1.0, 10.0);
        // 32 d wide, 16 cells of 2 d, 6 levels to d/32.
        assert_eq!((p.cells, p.surface_level), (16, 6));
        assert!((p.width - 32.0).abs() < 1e-12 && (p.h0 - 2.0).abs() < 1e-12);
        assert_eq!(p.bands[0], (0.15, 6));
        assert_eq!(p.bands[1], (0.5, 5));
        assert_eq!(p.bands[2], (1.5, 4));
        assert_eq!(p.bands[3], (2.0, 1));
        assert_eq!(p.bands.len(), 4);
        // Low Re: twice as wide, one more level.
        let p = MeshPlan::new(&CaseSettings::default(), 1.0, 0.1);
        assert!((p.width - 64.0).abs() < 1e-12, "{}", p.width);
        assert_eq!(p.surface_level, 7);
    }

    #[test]
    fn plan_covers_the_wanted_width_with_an_even_count() {
        let s = CaseSettings { cells_per_diameter: 16, ..Default::default() };
        let p = MeshPlan::new(&s, 4.86, 10.0);
        assert!(p.width >= 32.0 * 4.86 && p.cells % 2 == 0, "{p:?}");
        assert!((p.h0 / 2f64.powi(p.surface_level as i32) - 1.0 / 16.0).abs() < 1e-15);
        for w in p.bands.windows(2) {
            assert!(w[0].0 < w[1].0 && w[0].1 > w[1].1, "{:?}", p.bands);
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let s = CaseSettings { cells_per_diameter: 24, ..Default::default() };
        assert!(s.check().unwrap_err().to_string().contains("power of two"));
    }
}
