//! Particle snapshots that ParaView opens, in two formats: VTK XML unstructured grids (`.vtu`,
//! binary appended data, one file a frame, with a `.pvd` collection that makes the frames a
//! time series) and legacy VTK (POLYDATA, ASCII). Each holds the positions (m), velocity (m/s),
//! density (kg/m³), and the "timeline" group of the paper's figures — the fluid particles that
//! started within half a lattice layer of the box's mid-plane x = const, whose deformation
//! shows the flow — with the kind (0 fluid, 1 wall, 2 driven wall); the `.vtu` adds the
//! pressure (Pa) of the fluid's equation of state and the SPH internal energy per unit mass
//! (J/kg).

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::model::{Kind, System, Tait};

/// Whether particle `i` is on the timeline: a fluid particle that started within half of
/// `layer` (m) of the mid-plane x = const.
fn on_timeline(system: &System, i: usize, layer: f64) -> bool {
    let (p, d) = (&system.particles, &system.domain);
    let mid = 0.5 * (d.lo[0] + d.hi[0]);
    p.kind[i] == Kind::Fluid && (p.x_ref[i][0] - mid).abs() < 0.5 * layer
}

/// Writes `system` to `path` as legacy ASCII VTK (a `.vtk` file).
pub fn write_legacy(path: &Path, system: &System, layer: f64) -> std::io::Result<()> {
    let p = &system.particles;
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
        writeln!(w, "{}", on_timeline(system, i, layer) as u8)?;
    }
    w.flush()
}

/// One array of a `.vtu` file: its VTK type, name, components and little-endian bytes.
struct Array {
    kind: &'static str,
    name: &'static str,
    components: usize,
    bytes: Vec<u8>,
}

fn f64s(values: impl Iterator<Item = f64>) -> Vec<u8> {
    values.flat_map(f64::to_le_bytes).collect()
}

fn i32s(values: impl Iterator<Item = i32>) -> Vec<u8> {
    values.flat_map(i32::to_le_bytes).collect()
}

/// An array's block in the appended data, zlib-compressed as `vtkZLibDataCompressor` reads it
/// (header UInt64): one block, so the header is [1, size, size of the last block, compressed
/// size] and the compressed bytes follow.
fn compressed(bytes: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(bytes)?;
    let data = z.finish()?;
    let header = [1, bytes.len() as u64, bytes.len() as u64, data.len() as u64];
    Ok(header.iter().flat_map(|v| v.to_le_bytes()).chain(data).collect())
}

/// Writes `system` to `path` as a VTK XML unstructured grid (a `.vtu` file) of one vertex cell
/// a particle, every array in binary appended data, zlib-compressed; `eos` gives the pressure
/// (Pa) of each density. Particle ids are their order in the system at the frame.
pub fn write_vtu(path: &Path, system: &System, layer: f64, eos: &Tait) -> std::io::Result<()> {
    let p = &system.particles;
    let n = p.len();
    let point_data = [
        Array { kind: "Float64", name: "velocity", components: 3, bytes: f64s(p.v.iter().flatten().copied()) },
        Array { kind: "Float64", name: "density", components: 1, bytes: f64s(p.rho.iter().copied()) },
        Array { kind: "Float64", name: "pressure", components: 1, bytes: f64s(p.rho.iter().map(|r| eos.pressure(*r))) },
        Array { kind: "Float64", name: "internal_energy", components: 1, bytes: f64s(p.e.iter().copied()) },
        Array { kind: "UInt8", name: "kind", components: 1, bytes: p.kind.iter().map(|k| *k as u8).collect() },
        Array {
            kind: "UInt8",
            name: "timeline",
            components: 1,
            bytes: (0..n).map(|i| on_timeline(system, i, layer) as u8).collect(),
        },
    ];
    let points = Array { kind: "Float64", name: "position", components: 3, bytes: f64s(p.x.iter().flatten().copied()) };
    let cells = [
        Array { kind: "Int32", name: "connectivity", components: 1, bytes: i32s(0..n as i32) },
        Array { kind: "Int32", name: "offsets", components: 1, bytes: i32s(1..=n as i32) },
        // VTK_VERTEX.
        Array { kind: "UInt8", name: "types", components: 1, bytes: vec![1; n] },
    ];
    let blocks: Vec<Vec<u8>> =
        point_data.iter().chain([&points]).chain(&cells).map(|a| compressed(&a.bytes)).collect::<Result<_, _>>()?;
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    let mut offsets = blocks.iter().scan(0usize, |at, b| {
        let here = *at;
        *at += b.len();
        Some(here)
    });
    let mut header = |w: &mut BufWriter<std::fs::File>, a: &Array| -> std::io::Result<()> {
        let offset = offsets.next().expect("a block per array");
        writeln!(
            w,
            r#"<DataArray type="{}" Name="{}" NumberOfComponents="{}" format="appended" offset="{offset}"/>"#,
            a.kind, a.name, a.components
        )
    };
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        w,
        r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64" compressor="vtkZLibDataCompressor">"#
    )?;
    writeln!(w, "<!-- rheolab t = {:e} s -->\n<UnstructuredGrid>", system.time())?;
    writeln!(
        w,
        r#"<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{:e}</DataArray></FieldData>"#,
        system.time()
    )?;
    writeln!(w, r#"<Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#)?;
    writeln!(w, r#"<PointData Scalars="density" Vectors="velocity">"#)?;
    for a in &point_data {
        header(&mut w, a)?;
    }
    writeln!(w, "</PointData>\n<Points>")?;
    header(&mut w, &points)?;
    writeln!(w, "</Points>\n<Cells>")?;
    for a in &cells {
        header(&mut w, a)?;
    }
    writeln!(w, "</Cells>\n</Piece>\n</UnstructuredGrid>")?;
    write!(w, r#"<AppendedData encoding="raw">_"#)?;
    for block in &blocks {
        w.write_all(block)?;
    }
    writeln!(w, "\n</AppendedData>\n</VTKFile>")?;
    w.flush()
}

/// Writes the `.pvd` collection at `path` of `frames` (time (s), file name relative to the
/// collection), which ParaView opens as one time series.
pub fn write_pvd(path: &Path, frames: &[(f64, String)]) -> std::io::Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, r#"<?xml version="1.0"?>"#)?;
    writeln!(w, r#"<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">"#)?;
    writeln!(w, "<Collection>")?;
    for (t, file) in frames {
        writeln!(w, r#"<DataSet timestep="{t:e}" part="0" file="{file}"/>"#)?;
    }
    writeln!(w, "</Collection>\n</VTKFile>")?;
    w.flush()
}
