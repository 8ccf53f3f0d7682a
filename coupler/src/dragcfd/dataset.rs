// SPDX-License-Identifier: GPL-3.0-or-later
//! The dataset CSV: one row per finished case, appended (and flushed) as each case ends, so a
//! stopped generation keeps every finished case and a rerun skips them ([`Row::key`]).
//!
//! Columns (units: lengths in sphere diameters, coefficients on d_v, vectors in the template
//! frame): `shape` (the word that rebuilds it, [`super::ShapeSpec`]), `spheres`, `orientation`,
//! `dir_x..z` (flow direction), `re` (on d_v), `re_sphere` (on d_s), `d_v`, `extent`,
//! `cells_per_d`, `layers`, `domain_widths` (width over extent), `domain` (width), `solver`,
//! `cells`, `iterations`, `converged`, `cd`, `lift_x..z`, `torque_x..z` (about the centroid),
//! `viscous_share`, `sphere_cd` (per sphere, `;`-separated: its drag over 1/2 rho U^2 pi/4
//! d_s^2), `mesh_s`, `solve_s` (wall seconds).

use std::fs::OpenOptions;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub shape: String,
    pub spheres: usize,
    pub orientation: String,
    pub dir_x: f64,
    pub dir_y: f64,
    pub dir_z: f64,
    pub re: f64,
    pub re_sphere: f64,
    pub d_v: f64,
    pub extent: f64,
    pub cells_per_d: u32,
    pub layers: u32,
    pub domain_widths: f64,
    pub domain: f64,
    pub solver: String,
    pub cells: u64,
    pub iterations: u64,
    pub converged: bool,
    pub cd: f64,
    pub lift_x: f64,
    pub lift_y: f64,
    pub lift_z: f64,
    pub torque_x: f64,
    pub torque_y: f64,
    pub torque_z: f64,
    pub viscous_share: f64,
    pub sphere_cd: String,
    pub mesh_s: f64,
    pub solve_s: f64,
}

/// What makes two rows the same case: shape, orientation, Re and the numerical settings.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseKey {
    pub shape: String,
    pub orientation: String,
    pub re: f64,
    pub cells_per_d: u32,
    pub layers: u32,
    pub domain_widths: f64,
    pub solver: String,
}

impl Row {
    pub fn key(&self) -> CaseKey {
        CaseKey {
            shape: self.shape.clone(),
            orientation: self.orientation.clone(),
            re: self.re,
            cells_per_d: self.cells_per_d,
            layers: self.layers,
            domain_widths: self.domain_widths,
            solver: self.solver.clone(),
        }
    }

    /// The per-sphere drag coefficients.
    pub fn sphere_cds(&self) -> Result<Vec<f64>, String> {
        self.sphere_cd.split(';').filter(|s| !s.is_empty()).map(|s| s.parse::<f64>().map_err(|_| format!("sphere_cd entry '{s}' is not a number"))).collect()
    }

    pub fn dir(&self) -> [f64; 3] {
        [self.dir_x, self.dir_y, self.dir_z]
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("dataset {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("dataset {}, line {line}: {msg}", path.display())]
    Row { path: PathBuf, line: u64, msg: String },
}

/// Every row of a dataset file (none when it does not exist).
pub fn read(path: &Path) -> Result<Vec<Row>, DatasetError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut r = csv::Reader::from_path(path).map_err(|e| DatasetError::Io { path: path.into(), source: e.into() })?;
    let mut rows = Vec::new();
    for (i, rec) in r.deserialize::<Row>().enumerate() {
        let row = rec.map_err(|e| DatasetError::Row { path: path.into(), line: i as u64 + 2, msg: e.to_string() })?;
        row.sphere_cds().map_err(|msg| DatasetError::Row { path: path.into(), line: i as u64 + 2, msg })?;
        rows.push(row);
    }
    Ok(rows)
}

/// Appends one row (with the header when the file is new or empty) and flushes it.
pub fn append(path: &Path, row: &Row) -> Result<(), DatasetError> {
    let io = |source: std::io::Error| DatasetError::Io { path: path.into(), source };
    let fresh = std::fs::metadata(path).map(|m| m.len() == 0).unwrap_or(true);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let file = OpenOptions::new().create(true).append(true).open(path).map_err(io)?;
    let mut w = csv::WriterBuilder::new().has_headers(fresh).from_writer(file);
    w.serialize(row).map_err(|e| io(e.into()))?;
    w.flush().map_err(io)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn row(shape: &str, re: f64) -> Row {
        Row {
            shape: shape.into(),
            spheres: 2,
            orientation: "x".into(),
            dir_x: 1.0,
            dir_y: 0.0,
            dir_z: 0.0,
            re,
            re_sphere: re / 1.26,
            d_v: 1.26,
            extent: 2.0,
            cells_per_d: 16,
            layers: 3,
            domain_widths: 32.0,
            domain: 64.0,
            solver: "steady-laminar".into(),
            cells: 1000,
            iterations: 300,
            converged: true,
            cd: 1.5,
            lift_x: 0.0,
            lift_y: 0.0,
            lift_z: 0.0,
            torque_x: 0.0,
            torque_y: 0.0,
            torque_z: 0.0,
            viscous_share: 0.4,
            sphere_cd: "1.1;0.9".into(),
            mesh_s: 1.0,
            solve_s: 2.0,
        }
    }

    #[test]
    fn rows_round_trip_and_append() {
        let dir = std::env::temp_dir().join(format!("tandem-dataset-{}", std::process::id()));
        let path = dir.join("d.csv");
        let _ = std::fs::remove_file(&path);
        append(&path, &row("chain2", 1.0)).unwrap();
        append(&path, &row("chain2", 10.0)).unwrap();
        let rows = read(&path).unwrap();
        assert_eq!(rows, vec![row("chain2", 1.0), row("chain2", 10.0)]);
        assert_eq!(rows[0].sphere_cds().unwrap(), vec![1.1, 0.9]);
        assert_ne!(rows[0].key(), rows[1].key());
        std::fs::write(&path, std::fs::read_to_string(&path).unwrap().replace("1.1;0.9", "1.1;x")).unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("'x'"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
