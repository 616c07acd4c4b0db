//! Particle snapshots for ParaView (issue 40): a collapse's `.vtu` frames and their `.pvd`
//! series read back by a real VTK XML reader (meshio, in the venv `tools/test.sh` makes), every
//! field equal to the legacy ASCII snapshots of the same run.

use std::path::Path;
use std::process::Command;

use serde_json::{json, Value};

/// The LAMMPS tests' small collapse with the elastic pairs on (5,664 particles, 39 steps), a
/// frame every 10 steps, in `format`.
fn collapse(format: &str) -> Value {
    let mut spec = crate::lammps_engine::collapse();
    spec["run"]["snapshot_every"] = json!(10);
    spec["run"]["snapshot_format"] = json!(format);
    spec
}

/// `rheolab run SPEC --out DIR`.
fn run_into(spec: &Value, dir: &Path) {
    let file = dir.with_extension("json");
    std::fs::write(&file, spec.to_string()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rheolab")).arg("run").arg(&file).arg("--out").arg(dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_collapse_s_vtu_series_reads_back_in_a_vtk_reader_with_every_field() {
    let python = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/python-venv/bin/python");
    assert!(python.is_file(), "{} is missing: run tools/test.sh, which installs meshio there", python.display());
    let dir = tempfile::tempdir().unwrap();
    let (vtu, legacy) = (dir.path().join("vtu"), dir.path().join("legacy"));
    run_into(&collapse("vtu"), &vtu);
    run_into(&collapse("vtk_legacy"), &legacy);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/read.py");
    let out = Command::new(&python).arg(script).arg(&vtu).arg(&legacy).args(["1000", "2.0"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let read: Value = serde_json::from_slice(&out.stdout).unwrap();
    eprintln!("snapshots: {read}");
    // Step 0 and every 10th of the 39.
    assert_eq!((read["frames"].as_u64(), read["particles"].as_u64()), (Some(4), Some(5664)), "{read}");
    let (new, old) = (
        read["vtu_bytes_per_particle_frame"].as_f64().unwrap(),
        read["legacy_bytes_per_particle_frame"].as_f64().unwrap(),
    );
    assert!(new < old, "the .vtu frames ({new} B a particle) are larger than the legacy ones ({old})");
}
