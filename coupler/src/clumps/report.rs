// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem clump`: a template in its body frame, the LIGGGHTS command that uses it, and what its
//! geometry is (union volume, d_v, surface, sphericity, principal inertia, and the shading and
//! sphericities for flow along the three body axes). The command line only parses and prints.

use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{Unit, Vector3};

use super::geometry::ClumpProperties;
use super::liggghts::{diagonal_inertia, particletemplate_command, BodyFrame, LiggghtsLineError, MassMode, TemplateFix};
use super::shading::{directional_shading, DirectionalShading};
use super::shapes::{generate, Shape, ShapeError};
use super::template::{ClumpTemplate, TemplateError};

/// Where the template comes from.
#[derive(Debug, Clone)]
pub enum ClumpInput {
    Shape { shape: Shape, radius: f64, spacing: f64 },
    /// tandem's template file, or with `scale` a LIGGGHTS `.multisphere` file read as
    /// `spheres file PATH scale S` reads it.
    File { path: PathBuf, scale: Option<f64> },
}

#[derive(Debug, thiserror::Error)]
pub enum ClumpError {
    #[error(transparent)]
    Template(#[from] TemplateError),
    #[error(transparent)]
    Shape(#[from] ShapeError),
    #[error("the LIGGGHTS command: {0}")]
    Liggghts(#[from] LiggghtsLineError),
}

impl ClumpInput {
    /// The template, a description of it, and a default name for the file to write.
    pub fn load(&self) -> Result<(ClumpTemplate, String, PathBuf), ClumpError> {
        match self {
            ClumpInput::Shape { shape, radius, spacing } => {
                let t = generate(*shape, *radius, *spacing)?;
                let what = format!("{}, r = {} m, spacing {} (centre distance over diameter)", shape.describe(), radius, spacing);
                Ok((t, what, PathBuf::from(format!("{}.multisphere", shape.tag()))))
            }
            ClumpInput::File { path, scale } => {
                let t = match scale {
                    Some(s) => ClumpTemplate::from_multisphere_file(path, *s)?,
                    None => ClumpTemplate::from_file(path)?,
                };
                let what = match scale {
                    Some(s) => format!("{} (LIGGGHTS .multisphere, scale {s})", path.display()),
                    None => format!("{} (tandem template)", path.display()),
                };
                let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "clump".into());
                Ok((t, what, path.with_file_name(format!("{stem}-body.multisphere"))))
            }
        }
    }
}

/// Everything `tandem clump` prints and writes.
#[derive(Debug, Clone)]
pub struct ClumpReport {
    pub description: String,
    pub body: BodyFrame,
    /// The template file's text (body frame; LIGGGHTS reads it with `scale 1`).
    pub file_text: String,
    /// The `fix particletemplate/multisphere` command, when a density was given.
    pub command: Option<String>,
    pub density: Option<f64>,
    pub mass_mode: MassMode,
    /// Flow along +x, +y, +z of the body frame.
    pub axes: [DirectionalShading; 3],
    /// With a wanted coefficient of restitution: per resting direction (-x, +x, ... of the body
    /// frame) the spheres on the plane, what LIGGGHTS gives the clump and the coefficient to give
    /// LIGGGHTS instead (clumps::restitution).
    pub restitution: Option<(f64, Vec<Landing>)>,
}

/// One way a clump can land.
#[derive(Debug, Clone, PartialEq)]
pub struct Landing {
    /// e.g. "-z" (resting on the face whose outward normal is -z of the body frame).
    pub face: String,
    pub contacts: u32,
    /// What LIGGGHTS gives the clump with the wanted coefficient as its material's.
    pub uncorrected: f64,
    /// The coefficient to give LIGGGHTS so that this landing rebounds with the wanted one.
    pub corrected: f64,
}

/// The landings of `t` on the faces along its body axes, for a wanted restitution `e`.
pub fn landings(t: &ClumpTemplate, e: f64) -> Result<Vec<Landing>, super::restitution::RestitutionError> {
    use super::restitution::{clump_restitution, corrected_restitution, resting_contacts};
    let mut out = vec![];
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        for sign in [-1.0, 1.0] {
            let mut down = [0.0; 3];
            down[k] = sign;
            let contacts = resting_contacts(t, down);
            out.push(Landing {
                face: format!("{}{axis}", if sign < 0.0 { "-" } else { "+" }),
                contacts,
                uncorrected: clump_restitution(e, contacts)?,
                corrected: corrected_restitution(e, contacts)?,
            });
        }
    }
    Ok(out)
}

/// The report for `t`; `fix` (with its density) for the LIGGGHTS command, or None for the
/// geometry only.
pub fn clump_report(t: &ClumpTemplate, description: &str, fix: Option<&TemplateFix>) -> Result<ClumpReport, ClumpError> {
    let p = ClumpProperties::of(t);
    let body = BodyFrame::of(t, &p);
    let command = fix.map(|f| particletemplate_command(&body, f)).transpose()?;
    let mut header = vec![
        format!("clump template written by tandem clump: {description}"),
        "body frame: the union's centroid at the origin, axes along its principal axes of inertia".into(),
        "one sphere per line: x y z r (m); LIGGGHTS reads it as spheres file F scale 1".into(),
    ];
    if body.rotated {
        let o = body.origin;
        header.push(format!("moved from the input frame: centroid there ({:e}, {:e}, {:e}) m; body axes there:", o[0], o[1], o[2]));
        for (k, a) in body.axes.iter().enumerate() {
            header.push(format!("  {} = ({:.12}, {:.12}, {:.12})", ["x", "y", "z"][k], a[0], a[1], a[2]));
        }
    }
    let file_text = body.template.to_text(&header);
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()].map(|d| directional_shading(&body.template, &body.properties, &Unit::new_normalize(d)));
    Ok(ClumpReport {
        description: description.to_string(),
        command,
        density: fix.map(|f| f.density),
        mass_mode: fix.map_or(MassMode::UseDensity, |f| f.mass_mode),
        body,
        file_text,
        axes,
        restitution: None,
    })
}

impl ClumpReport {
    /// Writes the template file.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, &self.file_text)
    }
}

impl fmt::Display for ClumpReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = &self.body.properties;
        let t = &self.body.template;
        writeln!(f, "clump: {} ({} spheres)", self.description, t.len())?;
        if self.body.rotated {
            writeln!(f, "  moved into its body frame (centroid at the origin, principal axes); the template file says how")?;
        }
        writeln!(f, "union of the spheres (body frame):")?;
        // Touching spheres leave ~1e-16 of quadrature residue: shown as 0.
        let overlap = (1.0 - p.volume / p.sphere_volume_sum).max(0.0);
        writeln!(f, "  volume             {:.6e} m^3 (the spheres' sum {:.6e} m^3: {:.3} % counted twice)", p.volume, p.sphere_volume_sum, 100.0 * overlap)?;
        writeln!(f, "  d_v                {:.6e} m", p.d_v)?;
        writeln!(f, "  surface            {:.6e} m^2", p.surface)?;
        writeln!(f, "  sphericity         {:.6}", p.sphericity)?;
        let i = diagonal_inertia(p);
        write!(f, "  principal inertia  Ixx {:.6e}, Iyy {:.6e}, Izz {:.6e} m^5 per unit density", i[0], i[1], i[2])?;
        match self.density {
            Some(rho) => writeln!(f, " ({:.6e}, {:.6e}, {:.6e} kg m^2 at {rho} kg/m^3; mass {:.6e} kg)", rho * i[0], rho * i[1], rho * i[2], rho * p.volume)?,
            None => writeln!(f)?,
        }
        match &self.command {
            Some(c) => {
                writeln!(f, "LIGGGHTS (the inertia tensor is in the template file's frame; it is diagonal, so LIGGGHTS' body frame is that frame):")?;
                writeln!(f, "  {c}")?;
                if self.mass_mode == MassMode::UseVolume {
                    writeln!(f, "  (use_volume: LIGGGHTS takes its Monte-Carlo volume and centre of mass; use_density is exact)")?;
                }
                let id = c.split_whitespace().nth(1).unwrap_or("pts1");
                writeln!(f, "  with e.g.: fix pdd1 all particledistribution/discrete 15485867 1 {id} 1.0, an insertion fix using pdd1, and fix integr all multisphere")?;
            }
            None => writeln!(f, "LIGGGHTS: give --density RHO (kg/m^3) for the particletemplate/multisphere command")?,
        }
        writeln!(f, "flow along the body axes:")?;
        writeln!(f, "  flow  A_proj (m^2)   phi_perp   phi_par")?;
        for (k, a) in self.axes.iter().enumerate() {
            writeln!(f, "  +{}    {:.6e}   {:.6}   {:.6}", ["x", "y", "z"][k], a.projected_area, a.phi_perp, a.phi_par)?;
        }
        if let Some((e, landings)) = &self.restitution {
            writeln!(f, "restitution (LIGGGHTS damps each contact with the whole clump's mass: a landing on n spheres at once is damped sqrt(n) times more):")?;
            writeln!(f, "  resting on  spheres on the plane  LIGGGHTS gives e = {e}  give LIGGGHTS instead")?;
            for l in landings {
                writeln!(f, "  {:<10}  {:>19}  {:>20.4}  {:>21.4}", l.face, l.contacts, l.uncorrected, l.corrected)?;
            }
            writeln!(f, "  one coefficient cannot correct every landing (a clump landing on one sphere then rebounds with the corrected, higher e); coefficientRestitution is per atom-type pair")?;
        }
        writeln!(f, "per sphere (body frame; a_sh, a_bs, s for flow along +x | +y | +z):")?;
        writeln!(f, "  {:>3} {:>12} {:>12} {:>12} {:>11} {:>6}   {:>17} | {:>17} | {:>17}", "#", "x (m)", "y (m)", "z (m)", "r (m)", "a_f", "a_sh  a_bs     s", "a_sh  a_bs     s", "a_sh  a_bs     s")?;
        for (k, s) in t.spheres.iter().enumerate() {
            write!(f, "  {:>3} {:>12.5e} {:>12.5e} {:>12.5e} {:>11.4e} {:>6.4}  ", k + 1, s.x[0], s.x[1], s.x[2], s.r, p.free_surface_fraction[k])?;
            for (j, a) in self.axes.iter().enumerate() {
                write!(f, "{} {:.3} {:.3} {:>5.2}", if j > 0 { " |" } else { "" }, a.a_sh[k], a.a_bs[k], a.s[k])?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_and_the_file_agree() {
        let input = ClumpInput::Shape { shape: Shape::Square, radius: 1.5e-3, spacing: 0.9 };
        let (t, what, default_file) = input.load().unwrap();
        assert_eq!(default_file, PathBuf::from("square.multisphere"));
        let fix = TemplateFix { density: 2505.0, file: "square.multisphere".into(), ..Default::default() };
        let r = clump_report(&t, &what, Some(&fix)).unwrap();
        // The file reads back (as tandem and as LIGGGHTS read it) to the body-frame spheres.
        assert_eq!(ClumpTemplate::parse(&r.file_text, "square.multisphere").unwrap(), r.body.template);
        let text = r.to_string();
        assert!(text.contains("square of 2 x 2 spheres") && text.contains("fix pts1 all particletemplate/multisphere"), "{text}");
        // Face-on (+z) the four disks overlap pairwise; edge-on (+x) two hide two.
        assert!(r.axes[2].a_sh.iter().all(|a| *a == 0.0));
        assert!(r.axes[0].a_sh.iter().filter(|a| **a > 0.99).count() == 2);
        let geometry_only = clump_report(&t, &what, None).unwrap();
        assert!(geometry_only.command.is_none() && geometry_only.to_string().contains("give --density"));
    }
}
