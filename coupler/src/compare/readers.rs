// SPDX-License-Identifier: GPL-3.0-or-later
//! Parsers of the files a run leaves behind: tandem's series.csv and particle VTK, OpenFOAM
//! probes and field files, LIGGGHTS `fix print` files and `dump custom` files. Each returns
//! plain numbers; naming them is the source's job (source.rs).

use super::CompareError;
use std::path::Path;

pub(crate) fn read_text(path: &Path) -> Result<String, CompareError> {
    std::fs::read_to_string(path).map_err(|source| CompareError::Io { path: path.into(), source })
}

fn data(path: &Path, what: impl Into<String>) -> CompareError {
    CompareError::Data { path: path.into(), what: what.into() }
}

/// tandem's series.csv: header `time [s],name [unit],...`, one numeric row per coupling step.
/// Returns (name, unit) per column and the rows.
pub(crate) struct Csv {
    pub columns: Vec<(String, String)>,
    pub rows: Vec<Vec<f64>>,
}

pub(crate) fn read_series_csv(path: &Path) -> Result<Csv, CompareError> {
    let text = read_text(path)?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or_else(|| data(path, "empty file"))?;
    let columns: Vec<(String, String)> = header
        .split(',')
        .map(|h| {
            let h = h.trim();
            match (h.find('['), h.rfind(']')) {
                (Some(a), Some(b)) if b > a => (h[..a].trim().to_string(), h[a + 1..b].trim().to_string()),
                _ => (h.to_string(), String::new()),
            }
        })
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let row: Vec<f64> = line
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| data(path, format!("row {}: not numeric: {line}", i + 1)))?;
        if row.len() != columns.len() {
            return Err(data(path, format!("row {} has {} values for {} columns", i + 1, row.len(), columns.len())));
        }
        rows.push(row);
    }
    Ok(Csv { columns, rows })
}

/// One OpenFOAM probes file (`postProcessing/probes/<t>/<field>`): probe locations from the
/// `# Probe i (x y z)` header and per row the time and, per probe, 1 (scalar) or 3 (vector,
/// written `(a b c)`) values.
pub(crate) struct Probes {
    pub locations: Vec<[f64; 3]>,
    /// components per probe: 1 scalar, 3 vector, 6/9 tensors
    pub width: usize,
    pub times: Vec<f64>,
    /// rows[k][probe * width + component]
    pub rows: Vec<Vec<f64>>,
}

pub(crate) fn read_probes(path: &Path) -> Result<Probes, CompareError> {
    let text = read_text(path)?;
    let mut locations = Vec::new();
    let mut times = Vec::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut width = 0usize;
    for line in text.lines() {
        let l = line.trim();
        if l.is_empty() {
            continue;
        }
        if let Some(rest) = l.strip_prefix('#') {
            let rest = rest.trim();
            if let Some(loc) = rest.strip_prefix("Probe ") {
                if let (Some(a), Some(b)) = (loc.find('('), loc.rfind(')')) {
                    let v: Vec<f64> = loc[a + 1..b].split_whitespace().filter_map(|t| t.parse().ok()).collect();
                    if v.len() == 3 {
                        locations.push([v[0], v[1], v[2]]);
                    }
                }
            }
            continue;
        }
        // Vectors are written (a b c); count the values per probe from the parentheses.
        let groups = l.matches('(').count();
        let nums: Vec<f64> = l
            .replace(['(', ')'], " ")
            .split_whitespace()
            .map(|t| t.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| data(path, format!("not numeric: {l}")))?;
        if nums.len() < 2 {
            continue;
        }
        let values = nums.len() - 1;
        let w = values.checked_div(groups).unwrap_or(1);
        match rows.first() {
            None => width = w.max(1),
            Some(first) if first.len() != values => {
                return Err(data(path, format!("row at t = {} has {values} values, the first row {}", nums[0], first.len())));
            }
            Some(_) => {}
        }
        times.push(nums[0]);
        rows.push(nums[1..].to_vec());
    }
    Ok(Probes { locations, width: width.max(1), times, rows })
}

/// A LIGGGHTS `fix print ... file F title "..."` file: comment lines starting with `#` and rows of
/// numbers with a fixed column count. None when the file does not look like one.
pub(crate) struct PrintFile {
    pub title: String,
    pub rows: Vec<Vec<f64>>,
}

pub(crate) fn read_print_file(path: &Path) -> Result<Option<PrintFile>, CompareError> {
    let text = read_text(path)?;
    let mut title = String::new();
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for line in text.lines() {
        let l = line.trim();
        if l.is_empty() {
            continue;
        }
        if let Some(t) = l.strip_prefix('#') {
            if rows.is_empty() && title.is_empty() {
                title = t.trim().to_string();
            }
            continue;
        }
        let Ok(v) = l.split_whitespace().map(|t| t.parse::<f64>()).collect::<Result<Vec<f64>, _>>() else {
            return Ok(None);
        };
        if v.len() < 2 || rows.first().is_some_and(|r| r.len() != v.len()) {
            return Ok(None);
        }
        rows.push(v);
    }
    if rows.is_empty() {
        return Ok(None);
    }
    Ok(Some(PrintFile { title, rows }))
}

/// Particles at one time: positions, velocities, ids when known.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    pub time: f64,
    /// DEM step (dumps) or coupling step (tandem VTK, from the file name)
    pub step: Option<u64>,
    pub id: Vec<i64>,
    pub x: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    /// Sphere radii, m (tandem VTK files; empty where the source has none).
    pub radius: Vec<f64>,
}

/// Skips `<name> <type> [components] [LOOKUP_TABLE <table>]` after a legacy VTK `SCALARS`.
fn skip_scalars_header<'a>(tok: &mut std::iter::Peekable<impl Iterator<Item = &'a str>>) {
    tok.next();
    tok.next(); // type
    if tok.peek().is_some_and(|t| t.parse::<u32>().is_ok()) {
        tok.next(); // component count
    }
    if tok.peek() == Some(&"LOOKUP_TABLE") {
        tok.next();
        tok.next();
    }
}

/// tandem's particles_<step>.vtk (legacy ASCII written by output/vtk.rs): time from the title
/// line `tandem particles t=...`, POINTS, and POINT_DATA `id`, `radius` and `velocity`.
pub fn read_tandem_vtk(path: &Path) -> Result<Snapshot, CompareError> {
    let text = read_text(path)?;
    let mut lines = text.lines();
    let _version = lines.next();
    let title = lines.next().unwrap_or("");
    let time = title
        .split_whitespace()
        .find_map(|w| w.strip_prefix("t="))
        .and_then(|t| t.parse::<f64>().ok())
        .ok_or_else(|| data(path, format!("no 't=' in the title line '{title}'")))?;
    let step = path.file_stem().and_then(|s| s.to_str()).and_then(|s| s.rsplit('_').next()).and_then(|s| s.parse().ok());
    let mut tok = text.split_whitespace().peekable();
    let mut snap = Snapshot { time, step, ..Default::default() };
    let num = |t: Option<&str>| -> Result<f64, CompareError> { t.and_then(|t| t.parse().ok()).ok_or_else(|| data(path, "truncated or non-numeric data")) };
    while let Some(t) = tok.next() {
        match t {
            "POINTS" => {
                let n = num(tok.next())? as usize;
                tok.next(); // type
                for _ in 0..n {
                    snap.x.push([num(tok.next())?, num(tok.next())?, num(tok.next())?]);
                }
            }
            "SCALARS" if tok.peek() == Some(&"id") => {
                skip_scalars_header(&mut tok);
                for _ in 0..snap.x.len() {
                    snap.id.push(num(tok.next())? as i64);
                }
            }
            "SCALARS" if tok.peek() == Some(&"radius") => {
                skip_scalars_header(&mut tok);
                for _ in 0..snap.x.len() {
                    snap.radius.push(num(tok.next())?);
                }
            }
            "VECTORS" if tok.peek() == Some(&"velocity") => {
                tok.next();
                tok.next(); // type
                for _ in 0..snap.x.len() {
                    snap.v.push([num(tok.next())?, num(tok.next())?, num(tok.next())?]);
                }
            }
            _ => {}
        }
    }
    if snap.v.len() != snap.x.len() {
        return Err(data(path, "no 'VECTORS velocity' for every point"));
    }
    Ok(snap)
}

/// A LIGGGHTS (LAMMPS) text `dump custom` file, one or more frames. Needs columns x y z vx vy vz
/// (id optional). Frames carry the DEM step; their time is step * dt when dt is known.
pub(crate) fn read_dump(path: &Path, dt: Option<f64>) -> Result<Vec<Snapshot>, CompareError> {
    let text = read_text(path)?;
    let mut frames = Vec::new();
    let mut lines = text.lines();
    let mut step: Option<u64> = None;
    let mut count = 0usize;
    while let Some(line) = lines.next() {
        let l = line.trim();
        if l.starts_with("ITEM: TIMESTEP") {
            step = lines.next().and_then(|s| s.trim().parse().ok());
        } else if l.starts_with("ITEM: NUMBER OF ATOMS") {
            count = lines.next().and_then(|s| s.trim().parse().ok()).ok_or_else(|| data(path, "bad NUMBER OF ATOMS"))?;
        } else if let Some(cols) = l.strip_prefix("ITEM: ATOMS") {
            let cols: Vec<&str> = cols.split_whitespace().collect();
            let at = |name: &str| cols.iter().position(|c| *c == name);
            let (Some(ix), Some(iy), Some(iz), Some(ivx), Some(ivy), Some(ivz)) = (at("x"), at("y"), at("z"), at("vx"), at("vy"), at("vz")) else {
                return Err(data(path, "dump needs the columns x y z vx vy vz"));
            };
            let iid = at("id");
            let step_v = step.ok_or_else(|| data(path, "ATOMS before TIMESTEP"))?;
            let mut s = Snapshot { time: dt.map(|dt| step_v as f64 * dt).unwrap_or(f64::NAN), step: Some(step_v), ..Default::default() };
            for _ in 0..count {
                let row = lines.next().ok_or_else(|| data(path, format!("step {step_v}: fewer than {count} atom lines")))?;
                let v: Vec<f64> = row.split_whitespace().map(|t| t.parse::<f64>()).collect::<Result<_, _>>().map_err(|_| data(path, format!("not numeric: {row}")))?;
                if v.len() < cols.len() {
                    return Err(data(path, format!("step {step_v}: short atom line: {row}")));
                }
                s.x.push([v[ix], v[iy], v[iz]]);
                s.v.push([v[ivx], v[ivy], v[ivz]]);
                if let Some(i) = iid {
                    s.id.push(v[i] as i64);
                }
            }
            frames.push(s);
        }
    }
    Ok(frames)
}

/// The internalField of an OpenFOAM field file: `uniform v` / `uniform (a b c)` (returned as a
/// single value, `uniform = true`) or a nonuniform list. Values per cell: 1 scalar, 3 vector.
pub(crate) struct Field {
    pub width: usize,
    pub uniform: bool,
    pub values: Vec<f64>,
}

pub(crate) fn read_internal_field(path: &Path) -> Result<Field, CompareError> {
    let bytes = std::fs::read(path).map_err(|source| CompareError::Io { path: path.into(), source })?;
    let text = String::from_utf8_lossy(&bytes);
    let start = text.find("internalField").ok_or_else(|| data(path, "no internalField"))?;
    let rest = &text[start + "internalField".len()..];
    let vector = text.contains("volVectorField");
    let rest_t = rest.trim_start();
    if let Some(u) = rest_t.strip_prefix("uniform") {
        let end = u.find(';').ok_or_else(|| data(path, "internalField uniform without ';'"))?;
        let values: Vec<f64> = u[..end].replace(['(', ')'], " ").split_whitespace().map(|t| t.parse::<f64>()).collect::<Result<_, _>>().map_err(|_| data(path, "internalField uniform: not numeric"))?;
        if values.is_empty() {
            return Err(data(path, "internalField uniform: no value"));
        }
        return Ok(Field { width: values.len(), uniform: true, values });
    }
    let mesh_err = |e: crate::mesh::MeshError| data(path, e.to_string());
    if vector {
        let v = crate::mesh::field::read_internal_vector(path).map_err(mesh_err)?;
        Ok(Field { width: 3, uniform: false, values: v.iter().flat_map(|x| [x[0], x[1], x[2]]).collect() })
    } else {
        let v = crate::mesh::field::read_internal_scalar(path).map_err(mesh_err)?;
        Ok(Field { width: 1, uniform: false, values: v })
    }
}

/// nCells from the note of constant/polyMesh/owner (`note "nPoints:.. nCells:N ..."`).
pub(crate) fn mesh_cells(case: &Path) -> Option<usize> {
    let text = std::fs::read(case.join("constant/polyMesh/owner")).ok()?;
    let head = String::from_utf8_lossy(&text[..text.len().min(4096)]).into_owned();
    let i = head.find("nCells:")?;
    head[i + 7..].split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
}

/// The gravity vector of an OpenFOAM case's constant/g (`value (gx gy gz);`).
pub(crate) fn gravity(case: &Path) -> Option<[f64; 3]> {
    let text = std::fs::read_to_string(case.join("constant/g")).ok()?;
    let i = text.find("value")?;
    let rest = &text[i + 5..];
    let (a, b) = (rest.find('(')?, rest.find(')')?);
    let v: Vec<f64> = rest[a + 1..b].split_whitespace().filter_map(|t| t.parse().ok()).collect();
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// The first `timestep <dt>` of the LIGGGHTS input scripts (in.*) in `dir`.
pub(crate) fn liggghts_timestep(dir: &Path) -> Option<f64> {
    let mut files: Vec<_> = std::fs::read_dir(dir).ok()?.flatten().map(|e| e.path()).filter(|p| p.is_file() && p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("in."))).collect();
    files.sort();
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else { continue };
        for line in text.lines() {
            let mut w = line.split('#').next().unwrap_or("").split_whitespace();
            if w.next() == Some("timestep") {
                if let Some(dt) = w.next().and_then(|t| t.parse::<f64>().ok()) {
                    return Some(dt);
                }
            }
        }
    }
    None
}
