// SPDX-License-Identifier: GPL-3.0-or-later
//! Particles as a legacy-VTK unstructured grid of vertices (ParaView and meshio read it).
//! Written by hand: a dozen lines of a stable text format do not justify a VTK dependency.

use super::{io_err, OutputError};
use std::io::Write;
use std::path::Path;

pub struct ParticleFields<'a> {
    pub id: &'a [i32],
    pub radius: &'a [f64],
    pub x: &'a [[f64; 3]],
    pub v: &'a [[f64; 3]],
    pub force: &'a [[f64; 3]],
}

pub fn write_particles_vtk(path: &Path, time: f64, p: &ParticleFields) -> Result<(), OutputError> {
    let n = p.id.len();
    let file = std::fs::File::create(path).map_err(io_err(path))?;
    let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
    // Shortest round-trip decimals by ryu: core's `{:e}` took ~1/4 of the coupler's CPU time on
    // ErgunTestMPI with a VTK every 10 steps.
    let mut num = Numbers::default();
    let mut body = || -> std::io::Result<()> {
        writeln!(w, "# vtk DataFile Version 3.0\ntandem particles t={time:e}\nASCII\nDATASET UNSTRUCTURED_GRID")?;
        writeln!(w, "POINTS {n} double")?;
        for x in p.x {
            num.vec3(&mut w, x)?;
        }
        writeln!(w, "CELLS {n} {}", 2 * n)?;
        for i in 0..n {
            w.write_all(b"1 ")?;
            num.int(&mut w, i)?;
        }
        writeln!(w, "CELL_TYPES {n}")?;
        for _ in 0..n {
            w.write_all(b"1\n")?;
        }
        writeln!(w, "POINT_DATA {n}\nSCALARS id int 1\nLOOKUP_TABLE default")?;
        for &id in p.id {
            num.int(&mut w, id)?;
        }
        writeln!(w, "SCALARS radius double 1\nLOOKUP_TABLE default")?;
        for &r in p.radius {
            w.write_all(num.float(r))?;
            w.write_all(b"\n")?;
        }
        for (name, a) in [("velocity", p.v), ("fluid_force", p.force)] {
            writeln!(w, "VECTORS {name} double")?;
            for x in a {
                num.vec3(&mut w, x)?;
            }
        }
        w.flush()
    };
    body().map_err(io_err(path))
}

/// Number formatting buffers (ryu for floats, itoa for integers: both allocation-free).
#[derive(Default)]
struct Numbers {
    f: ryu::Buffer,
    i: itoa::Buffer,
}

impl Numbers {
    /// A float as the shortest decimal that reads back to it (ryu writes NaN, inf and -inf as
    /// core does).
    fn float(&mut self, x: f64) -> &[u8] {
        self.f.format(x).as_bytes()
    }

    fn vec3(&mut self, w: &mut impl Write, x: &[f64; 3]) -> std::io::Result<()> {
        w.write_all(self.float(x[0]))?;
        w.write_all(b" ")?;
        w.write_all(self.float(x[1]))?;
        w.write_all(b" ")?;
        w.write_all(self.float(x[2]))?;
        w.write_all(b"\n")
    }

    fn int(&mut self, w: &mut impl Write, i: impl itoa::Integer) -> std::io::Result<()> {
        w.write_all(self.i.format(i).as_bytes())?;
        w.write_all(b"\n")
    }
}

#[cfg(test)]
mod tests {
    use super::Numbers;

    /// Non-finite values come out as core's `{}` writes them (what readers of the old files saw).
    #[test]
    fn non_finite_numbers_read_as_before() {
        let mut n = Numbers::default();
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(std::str::from_utf8(n.float(x)).unwrap(), format!("{x:e}"));
        }
        assert_eq!(std::str::from_utf8(n.float(-3.25e-3)).unwrap().parse::<f64>().unwrap(), -3.25e-3);
    }
}
