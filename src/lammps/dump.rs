//! Reads the frames of a LAMMPS `dump custom` file (sorted by id) and writes each into a
//! [`System`] built from the same spec.

use std::io::BufRead;

use crate::model::System;

/// The per-atom columns the export asks LAMMPS to dump, in order: positions (m, wrapped) and
/// image counts, velocity (m/s), force (N: `fix store/force`'s, taken before a driven wall's
/// force is set, so rheolab's f), density (kg/m³), internal energy (J).
pub const COLUMNS: &str = "id type x y z ix iy iz vx vy vz f_force[1] f_force[2] f_force[3] c_props[1] c_props[2]";

/// One dumped step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Step number (–).
    pub step: u64,
    /// Atom ids (rheolab id + 1), in dump order.
    pub id: Vec<u32>,
    /// Wrapped positions (m).
    pub x: Vec<[f64; 3]>,
    /// Periodic image counts.
    pub image: Vec<[i32; 3]>,
    /// Velocities (m/s).
    pub v: Vec<[f64; 3]>,
    /// Forces (N).
    pub f: Vec<[f64; 3]>,
    /// Densities (kg/m³).
    pub rho: Vec<f64>,
    /// Internal energies (J).
    pub e: Vec<f64>,
}

/// The frames of a dump, read one at a time.
pub struct Frames<R> {
    reader: R,
    line: u64,
}

impl<R: BufRead> Frames<R> {
    pub fn new(reader: R) -> Self {
        Frames { reader, line: 0 }
    }

    /// The reader the frames come from.
    pub fn reader_mut(&mut self) -> &mut R {
        &mut self.reader
    }

    fn next_line(&mut self) -> Result<Option<String>, String> {
        self.line += 1;
        let mut line = String::new();
        match self.reader.read_line(&mut line) {
            Ok(0) => Ok(None),
            Ok(_) => {
                let end = line.trim_end_matches(['\n', '\r']).len();
                line.truncate(end);
                Ok(Some(line))
            }
            Err(e) => Err(format!("reading the dump at line {}: {e}", self.line)),
        }
    }

    fn expect_line(&mut self, what: &str) -> Result<String, String> {
        self.next_line()?.ok_or_else(|| format!("the dump ends at line {} where {what} was due", self.line))
    }

    /// The next frame, `None` at the end of the file.
    pub fn next_frame(&mut self) -> Result<Option<Frame>, String> {
        let Some(head) = self.next_line()? else { return Ok(None) };
        if !head.starts_with("ITEM: TIMESTEP") {
            return Err(format!("line {}: {head:?} where ITEM: TIMESTEP was due", self.line));
        }
        let step = number::<u64>(&self.expect_line("the step")?, self.line)?;
        self.expect_line("ITEM: NUMBER OF ATOMS")?;
        let n = number::<usize>(&self.expect_line("the atom count")?, self.line)?;
        for _ in 0..4 {
            self.expect_line("the box bounds")?;
        }
        let header = self.expect_line("ITEM: ATOMS")?;
        let columns = header.strip_prefix("ITEM: ATOMS ").unwrap_or_default();
        if columns != COLUMNS {
            return Err(format!("line {}: dump columns {columns:?}, expected {COLUMNS:?}", self.line));
        }
        let mut frame = Frame { step, ..Frame::default() };
        for _ in 0..n {
            let row = self.expect_line("an atom")?;
            let line = self.line;
            let w: Vec<&str> = row.split_ascii_whitespace().collect();
            if w.len() != 16 {
                return Err(format!("line {line}: {} columns, expected 16", w.len()));
            }
            let f = |k: usize| number::<f64>(w[k], line);
            let i = |k: usize| number::<i32>(w[k], line);
            frame.id.push(number(w[0], line)?);
            frame.x.push([f(2)?, f(3)?, f(4)?]);
            frame.image.push([i(5)?, i(6)?, i(7)?]);
            frame.v.push([f(8)?, f(9)?, f(10)?]);
            frame.f.push([f(11)?, f(12)?, f(13)?]);
            frame.rho.push(f(14)?);
            frame.e.push(f(15)?);
        }
        Ok(Some(frame))
    }
}

fn number<T: std::str::FromStr>(s: &str, line: u64) -> Result<T, String> {
    s.trim().parse().map_err(|_| format!("line {line}: {s:?} is not a number of the expected kind"))
}

/// Writes `frame` into `system` (whose particles it must hold, by id) and sets its clock.
pub fn load(frame: &Frame, system: &mut System) -> Result<(), String> {
    let n = system.particles.len();
    if frame.id.len() != n {
        return Err(format!("frame of step {} holds {} atoms, the system {n}", frame.step, frame.id.len()));
    }
    let index = system.particles.index_by_id();
    let p = &mut system.particles;
    for (k, &id) in frame.id.iter().enumerate() {
        let i = *id
            .checked_sub(1)
            .and_then(|id| index.get(id as usize))
            .ok_or_else(|| format!("frame of step {}: atom id {id} outside 1..={n}", frame.step))?;
        p.x[i] = frame.x[k];
        p.image[i] = frame.image[k];
        p.v[i] = frame.v[k];
        p.f[i] = frame.f[k];
        p.rho[i] = frame.rho[k];
        p.e[i] = frame.e[k];
    }
    system.restore(frame.step);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dump_reads_back_frame_by_frame_and_names_what_is_wrong() {
        let atoms = "1 1 0.5 0.25 0.125 0 -1 2 1e-3 0 0 1e-9 0 0 1000.5 2e-12\n";
        let frame = format!(
            "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp mm\n0 1\n0 1\n0 1\nITEM: ATOMS {COLUMNS}\n{atoms}"
        );
        let two = format!("{frame}{}", frame.replace("\n7\n", "\n8\n"));
        let mut frames = Frames::new(two.as_bytes());
        let first = frames.next_frame().unwrap().unwrap();
        assert_eq!((first.step, first.id.clone(), first.image[0]), (7, vec![1], [0, -1, 2]));
        assert_eq!(
            (first.x[0], first.v[0][0], first.f[0][0], first.rho[0], first.e[0]),
            ([0.5, 0.25, 0.125], 1e-3, 1e-9, 1000.5, 2e-12)
        );
        assert_eq!(frames.next_frame().unwrap().unwrap().step, 8);
        assert_eq!(frames.next_frame().unwrap(), None);
        let cut = &frame[..frame.len() - atoms.len()];
        assert!(Frames::new(cut.as_bytes()).next_frame().unwrap_err().contains("an atom was due"));
        let wrong = frame.replace("c_props[2]", "c_other");
        assert!(Frames::new(wrong.as_bytes()).next_frame().unwrap_err().contains("dump columns"));
    }
}
