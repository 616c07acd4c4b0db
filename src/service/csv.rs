//! CSV export of the result tables, units in the header.

use super::store::Modulus;

fn cell(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| v.to_string())
}

/// The rheometer table: one row per run, γ0 in percent.
pub fn moduli(rows: &[Modulus]) -> String {
    let mut out = String::from(
        "run_id,gamma0 (%),omega (rad/s),G' (Pa),G'' (Pa),tan_delta (-),delta (deg),|G*| (Pa),|eta*| (Pa s),I3/I1 (-),clean,corrected\n",
    );
    for m in rows {
        let line = [
            m.run_id.to_string(),
            (100.0 * m.gamma0).to_string(),
            m.omega.to_string(),
            cell(m.g_storage),
            cell(m.g_loss),
            cell(m.tan_delta),
            cell(m.phase_angle_deg),
            cell(m.g_complex_abs),
            cell(m.eta_complex_abs),
            cell(m.i3_i1),
            m.clean.to_string(),
            m.corrected.to_string(),
        ];
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}
