//! `rheolab calibrate`: the parameters of a base spec whose simulated moduli match a measured
//! table, searched in this process ([`rheolab::calibrate`]).

use std::path::Path;

use anyhow::{Context, Result};
use rheolab::analysis::measured::{self, Measured};
use rheolab::calibrate::{self, Calibrated, Calibration};
use rheolab::plot::figures;
use rheolab::table::Modulus;

/// Calibrates the spec at `base` against the table at `table` within `budget` runs (`soft`:
/// ε_Soft/ε_CS too), printing the parameters with their standard errors, the misfit and the
/// runs used, or with `json` the whole result; `out` receives `calibration.svg`, the measured
/// and simulated moduli on one figure.
pub fn run(table: &Path, base: &Path, budget: usize, soft: bool, json: bool, out: Option<&Path>) -> Result<()> {
    let text = std::fs::read_to_string(table).with_context(|| format!("reading {}", table.display()))?;
    let rows = measured::parse(&text).with_context(|| format!("reading {}", table.display()))?;
    let spec_text = std::fs::read_to_string(base).with_context(|| format!("reading {}", base.display()))?;
    let spec = serde_json::from_str(&spec_text).with_context(|| format!("{} is not valid JSON", base.display()))?;
    let name = table.file_stem().map_or("calibration".into(), |s| format!("calibration {}", s.to_string_lossy()));
    let mut calibration =
        Calibration::new(spec, &rows, budget, soft, &name).map_err(|e| anyhow::anyhow!("cannot calibrate:\n{e}"))?;
    let bar = crate::progress(budget);
    calibrate::run_locally(&mut calibration, |c| {
        let r = c.result();
        bar.set_position(r.runs as u64);
        bar.set_message(format!("misfit {:.3e}", r.misfit.unwrap_or(f64::NAN)));
    })
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();
    let result = calibration.result();
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let path = dir.join("calibration.svg");
        std::fs::write(&path, figure(&result, &name, &rows)).with_context(|| format!("writing {}", path.display()))?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&result)?);
    } else {
        print(&result);
    }
    Ok(())
}

/// The moduli figure of the best evaluation with the measured table over it.
fn figure(result: &Calibrated, name: &str, measured: &[Measured]) -> String {
    let by_omega = result.axis == "drive.angular_frequency";
    let other = |m: &Measured| if by_omega { m.gamma0 } else { m.omega };
    let rows: Vec<Modulus> = result
        .overlay
        .iter()
        .zip(measured.iter().filter(|m| m.g_storage > 0.0 && m.g_loss > 0.0))
        .map(|(o, m)| {
            let x_other = other(m).unwrap_or(f64::NAN);
            Modulus {
                run_id: 0,
                gamma0: if by_omega { x_other } else { o.x },
                omega: if by_omega { o.x } else { x_other },
                g_storage: o.g_storage,
                g_loss: o.g_loss,
                g_storage_se: None,
                g_loss_se: None,
                tan_delta: None,
                phase_angle_deg: None,
                g_complex_abs: None,
                eta_complex_abs: None,
                i3_i1: None,
                clean: true,
                corrected: true,
                n1: None,
                n1_second_harmonic: None,
            }
        })
        .collect();
    let overlay = figures::Overlay { fit: None, dataset: Some((name, measured)), lve_tolerance: None };
    figures::moduli(&rows, if by_omega { "omega" } else { "gamma0" }, overlay).to_svg()
}

fn print(r: &Calibrated) {
    let state = if r.converged { "converged" } else { "stopped at its budget" };
    println!(
        "calibrated against {} points over {} ({state}): {} evaluations, {} runs of a budget of {}",
        r.points, r.axis, r.evaluations, r.runs, r.budget
    );
    for p in &r.parameters {
        let se = p.standard_error.map_or("undetermined".into(), |s| format!("{s:.3e}"));
        println!("  {:<22} = {:>11.4e} ± {se} {} (started at {:.4e})", p.path, p.value, p.unit, p.start);
    }
    println!("  (standard errors: s² (JᵀJ)⁻¹, J the forward-difference Jacobian of the log residuals at the optimum)");
    match (r.misfit, r.rms_log_residual) {
        (Some(m), Some(rms)) => println!("  misfit (sum of squared log residuals) {m:.4e}, RMS log residual {rms:.4e}"),
        _ => println!("  no evaluation gave moduli"),
    }
}
