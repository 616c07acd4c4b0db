//! Legacy VTK snapshots (POLYDATA, ASCII) that ParaView opens: positions, velocity, density,
//! kind and the "timeline" group of the paper's figures — the fluid particles that started
//! within half a lattice layer of the box's mid-plane x = const, whose deformation shows the
//! flow.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::model::{Kind, System};

/// Writes `system` to `path` (a `.vtk` file).
pub fn write(path: &Path, system: &System, layer: f64) -> std::io::Result<()> {
    let p = &system.particles;
    let d = &system.domain;
    let mid = 0.5 * (d.lo[0] + d.hi[0]);
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "# vtk DataFile Version 3.0\nrheolab t = {:e} s\nASCII\nDATASET POLYDATA", system.time())?;
    writeln!(w, "POINTS {} double", p.len())?;
    for x in &p.x {
        writeln!(w, "{:e} {:e} {:e}", x[0], x[1], x[2])?;
    }
    writeln!(w, "VERTICES {} {}", p.len(), 2 * p.len())?;
    for i in 0..p.len() {
        writeln!(w, "1 {i}")?;
    }
    writeln!(w, "POINT_DATA {}\nVECTORS velocity double", p.len())?;
    for v in &p.v {
        writeln!(w, "{:e} {:e} {:e}", v[0], v[1], v[2])?;
    }
    writeln!(w, "SCALARS density double 1\nLOOKUP_TABLE default")?;
    for rho in &p.rho {
        writeln!(w, "{rho:e}")?;
    }
    writeln!(w, "SCALARS kind int 1\nLOOKUP_TABLE default")?;
    for k in &p.kind {
        writeln!(w, "{}", *k as u8)?;
    }
    writeln!(w, "SCALARS timeline int 1\nLOOKUP_TABLE default")?;
    for i in 0..p.len() {
        let on = p.kind[i] == Kind::Fluid && (p.x_ref[i][0] - mid).abs() < 0.5 * layer;
        writeln!(w, "{}", on as u8)?;
    }
    w.flush()
}
