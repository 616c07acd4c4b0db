//! Body-force-driven pipe flow: from the Newtonian parabola to the Bingham plug.
//!
//! A fluid cylinder of radius R (axis x, periodic along it) inside a wall shell one kernel
//! support thick, body force f along +x on the fluid. Measured: the radial profile u(r) in
//! bins dL/2 wide, averaged over the last fifth of the run; the flow rate; u_max; a Bingham
//! fit with the driving G = ρ f known and the no-slip radius fitted within one dL outside R;
//! the Buckingham–Reiner flow rate of that fit; the wall shear stress ρ f R / 2; the regime
//! ([`crate::analysis::regime::classify`]). The fit assumes steady flow, and the result says
//! whether the run got there: the wall takes the whole body force (F_wall = M f) and Q holds
//! across the window, with the Fourier number νt/R² beside it; an unsteady pipe is
//! `developing`, whatever its profile looks like (a start-up's flat core is no plug).
//!
//! `fluid.elastic_walls` defaults to true: a gel adheres to its pipe, so the network is
//! anchored to the wall as the rheometer sample is to its plates; without the anchor it slides
//! as a plug on a viscous film (wall slip), which is a different experiment.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::{setup, Fact, Probe, Readout, Scene};
use crate::analysis::analytic::Reference;
use crate::analysis::groups::Groups;
use crate::analysis::numbers::number as nan_if_null;
use crate::analysis::predicted::{self, Predicted};
use crate::analysis::regime::Regime;
use crate::analysis::steady::SteadyState;
use crate::analysis::{analytic, bingham, groups, pipe_startup, profile, regime};
use crate::model::{paper, Domain, Kind, Motion, Particles, Region, System, WallModel};
use crate::plot::svg::{number, Axis, Figure, Mark, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::{Plan, Scales};
use crate::table::{ProfileBin, Tables};

/// The profile is averaged over this last fraction of the run.
const AVERAGE_OVER: f64 = 0.2;
/// Samples taken in the averaging window (the flow rate and wall force are sampled at the same
/// stride over the whole run).
const SAMPLES: u64 = 50;
/// Trial no-slip radii between R and R + dL.
const SLIP_STEPS: usize = 20;

/// The pipe.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = PipeGeometry)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Pipe radius R (m); at least 2 kernel supports.
    pub radius: f64,
    /// Periodic length along the axis x (m), rounded to whole lattice cells; at least 1.1 h.
    pub length: f64,
}

/// What drives the flow.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = PipeDrive)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Body force per unit mass along the axis (m/s²), finite and non-zero.
    pub body_force: f64,
}

/// Pipe flow: its pipe and drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pipe {
    pub geometry: Geometry,
    pub drive: Drive,
}

/// Parses the scene parts of a `pipe` spec.
pub fn parse(geometry: &Value, drive: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<Box<dyn Scene>> {
    let g: Option<Geometry> = ck.part("geometry", geometry);
    if let Some(g) = g {
        ck.thick("geometry.radius", g.radius, 2.0, lattice.dl, lattice.h);
        setup::check_periodic(ck, "geometry.length", g.length, lattice);
    }
    let d: Drive = ck.part("drive", drive)?;
    if !d.body_force.is_finite() || d.body_force == 0.0 {
        ck.fail("drive.body_force", d.body_force, "must be finite and non-zero");
    }
    Some(Box::new(Pipe { geometry: g?, drive: d }))
}

impl Scene for Pipe {
    fn name(&self) -> &'static str {
        "pipe"
    }

    fn geometry(&self) -> Value {
        json!(self.geometry)
    }

    fn drive(&self) -> Value {
        json!(self.drive)
    }

    fn periodic_lengths(&self, lattice: &LatticeSpec) -> Vec<(&'static str, f64)> {
        vec![("geometry.length", setup::whole_cells(self.geometry.length, lattice.dl))]
    }

    fn estimated_particles(&self, lattice: &LatticeSpec) -> f64 {
        let wall = paper::wall_thickness(lattice.h, lattice.dl);
        let g = self.geometry;
        std::f64::consts::PI * (g.radius + wall).powi(2) * g.length / setup::site_volume(lattice)
    }

    fn default_t_end(&self, nu: f64) -> f64 {
        // R²/ν is 5.8 decay times of the slowest Newtonian mode R²/(λ1² ν): within 0.3 % of
        // steady flow; slower (viscoelastic) fluids set run.t_end.
        self.geometry.radius * self.geometry.radius / nu.max(f64::MIN_POSITIVE)
    }

    fn body_force(&self) -> [f64; 3] {
        [self.drive.body_force, 0.0, 0.0]
    }

    fn build(&self, spec: &Spec, plan: &Plan) -> (System, Box<dyn Probe>) {
        let (dl, h) = (spec.lattice.dl, spec.lattice.h);
        let lat = setup::lattice(&spec.lattice);
        let length = setup::whole_cells(self.geometry.length, dl);
        let wall = paper::wall_thickness(h, dl);
        let (r, rho0) = (self.geometry.radius, spec.fluid.rho0);
        let mass = lat.particle_mass(rho0);
        let shell = |r_in, r_out| Region::Shell { axis: 0, centre: [0.0, 0.0], r_in, r_out, lo: 0.0, hi: length };
        let mut particles = Particles::default();
        for (kind, region) in [(Kind::Fluid, shell(0.0, r)), (Kind::Wall, shell(r, r + wall))] {
            for x in lat.fill(&region) {
                particles.push(kind, x, mass, rho0);
            }
        }
        let outer = r + wall + dl;
        let domain = Domain {
            lo: [0.0, -outer, -outer],
            hi: [length, outer, outer],
            periodic: [true, false, false],
            sliding: false,
        };
        let system = setup::system(particles, domain, setup::model(spec, self.body_force()), Motion::Still, plan);
        let window = ((AVERAGE_OVER * plan.steps as f64) as u64).max(1);
        let nu = spec.kinematic_viscosity();
        let probe = Profiler {
            radius: r,
            length,
            body_force: self.drive.body_force,
            rho: rho0,
            nu,
            dl,
            t_end: spec.run.t_end,
            newtonian: spec.fluid.eps_cs == 0.0,
            walls: spec.run.walls,
            every: (window / SAMPLES).max(1),
            profiles: Vec::new(),
            history: Vec::new(),
        };
        (system, Box::new(probe))
    }

    fn predict(&self, spec: &Spec, p: &mut Predicted) {
        let (r, g) = (self.geometry.radius, spec.fluid.rho0 * self.drive.body_force);
        p.newtonian_flow_rate = Some(predicted::newtonian_pipe_flow_rate(r, g, p.mu));
        p.bingham_number = p.yield_stress.map(|ty| predicted::bingham_number(ty, r, g));
        p.break_up_time =
            p.yield_strain.and_then(|y| predicted::creep_break_up_time(g * r / 2.0, p.elastic_modulus, p.mu, y));
    }

    fn groups(&self, spec: &Spec, g: &mut Groups) {
        let fx = self.drive.body_force.abs();
        g.pi1 = Some(groups::pi1(fx, spec.fluid.rho0, spec.lattice.h, g.mu));
        g.pi1_units = Some("m^4 (the paper's definition with mu in Pa s)".into());
        g.ga = Some(groups::galileo(fx, spec.lattice.h, g.mu / spec.fluid.rho0));
    }
}

/// What the pipe measures: the axial velocities by radius, the flow rate and the force the
/// fluid puts on the wall.
struct Profiler {
    radius: f64,
    length: f64,
    body_force: f64,
    rho: f64,
    nu: f64,
    dl: f64,
    t_end: f64,
    newtonian: bool,
    walls: WallModel,
    /// Steps between samples.
    every: u64,
    /// (t, (r, u) of every fluid particle) in the averaging window: the last fifth of the
    /// time run so far.
    profiles: Vec<(f64, Vec<(f64, f64)>)>,
    /// The flow rate and wall force over the whole run.
    history: Vec<Flow>,
}

/// One sample of the pipe's flow as a whole.
#[derive(Clone, Copy, Debug)]
struct Flow {
    /// Time (s).
    t: f64,
    /// Volumetric flow rate (m³/s).
    q: f64,
    /// Axial force of the fluid on the wall over the total body force on the fluid (–).
    balance: f64,
}

/// Largest force imbalance |1 − F_wall/(M f)| and relative change of Q over the averaging
/// window that count as steady flow (–): a Newtonian start-up is within it from νt/R² ≈ 0.6
/// on (the Fourier–Bessel series: the slowest mode decays as e^{−5.78 νt/R²}).
const STEADY_THRESHOLD: f64 = 0.02;
/// The fraction of the yield-free (Newtonian) flow rate below which a pipe counts as plugged
/// (–): its change of Q is measured against this floor.
const QUIET_FLOW: f64 = 0.01;
impl Profiler {
    fn radial(x: [f64; 3]) -> f64 {
        (x[1] * x[1] + x[2] * x[2]).sqrt()
    }

    /// Volumetric flow rate Σ u_i V_i / L (m³/s), V_i = m_i/ρ_i.
    fn flow_rate(&self, system: &System) -> f64 {
        let p = &system.particles;
        p.of_kind(Kind::Fluid).map(|i| p.v[i][0] * p.mass[i] / p.rho[i]).sum::<f64>() / self.length
    }
}

impl Profiler {
    /// The samples of the averaging window at time `now` (s): the last fifth of the run so far.
    fn window(&self, now: f64) -> impl Iterator<Item = &Flow> {
        self.history.iter().filter(move |s| s.t >= (1.0 - AVERAGE_OVER) * now)
    }

    /// Whether the flow is steady at `now` (s), with dQ/dt (m³/s²) and the mean force balance
    /// F_wall/(M f) (–) over the averaging window. The criterion is the larger of the force
    /// imbalance |1 − F_wall/(M f)| and the relative change of Q across the window: in steady
    /// flow the wall takes the whole body force and Q holds.
    fn steady_state(&self, now: f64) -> (SteadyState, Option<f64>, Option<f64>) {
        let w: Vec<&Flow> = self.window(now).collect();
        let criterion = "the larger of the force imbalance |1 − F_wall/(M f)| and the relative change of the flow rate across the averaging window (the last fifth of the run; against at least 1 % of the yield-free flow rate)";
        if w.len() < 3 {
            return (SteadyState::judge(criterion, None, STEADY_THRESHOLD), None, None);
        }
        let n = w.len() as f64;
        let (tm, qm) = (w.iter().map(|s| s.t).sum::<f64>() / n, w.iter().map(|s| s.q).sum::<f64>() / n);
        let stt: f64 = w.iter().map(|s| (s.t - tm).powi(2)).sum();
        let dq_dt = w.iter().map(|s| (s.t - tm) * (s.q - qm)).sum::<f64>() / stt;
        let balance = w.iter().map(|s| s.balance).sum::<f64>() / n;
        let span = w[w.len() - 1].t - w[0].t;
        // A plugged pipe barely flows: its change of Q counts against a floor of 1 % of the
        // yield-free flow rate, not against a Q near zero.
        let floor = QUIET_FLOW * std::f64::consts::PI * self.radius.powi(4) * self.body_force.abs() / (8.0 * self.nu);
        let change = (dq_dt * span).abs() / qm.abs().max(floor);
        let value = (1.0 - balance).abs().max(change);
        (SteadyState::judge(criterion, Some(value), STEADY_THRESHOLD), Some(dq_dt), Some(balance))
    }
}

impl Probe for Profiler {
    fn scales(&self) -> Scales {
        // The Newtonian centre-line speed, or the free acceleration f t of a run shorter than
        // its development time: an upper bound for any elastic fluid.
        let development = self.radius * self.radius / (4.0 * self.nu);
        Scales { velocity: self.body_force.abs() * development.min(self.t_end), gap_loading: None }
    }

    fn sample(&mut self, system: &System) {
        if !system.steps().is_multiple_of(self.every) {
            return;
        }
        let p = &system.particles;
        let t = system.time();
        let mass: f64 = p.of_kind(Kind::Fluid).map(|i| p.mass[i]).sum();
        let balance = system.force_on(Kind::Wall)[0] / (mass * self.body_force);
        self.history.push(Flow { t, q: self.flow_rate(system), balance });
        // The window trails the run: a run extended until steady ends where it holds.
        self.profiles.retain(|(ts, _)| *ts >= (1.0 - AVERAGE_OVER) * t);
        self.profiles.push((t, p.of_kind(Kind::Fluid).map(|i| (Self::radial(p.x[i]), p.v[i][0])).collect()));
    }

    fn steady(&mut self, system: &System) -> Option<bool> {
        Some(self.steady_state(system.time()).0.reached)
    }

    fn finish(&mut self, system: &System, complete: bool) -> (super::Result, Option<Reference>) {
        let p = &system.particles;
        let now = system.time();
        // An unstable run stops before the window: use its last state.
        self.profiles.retain(|(ts, _)| *ts >= (1.0 - AVERAGE_OVER) * now);
        if self.profiles.is_empty() {
            self.profiles.push((now, p.of_kind(Kind::Fluid).map(|i| (Self::radial(p.x[i]), p.v[i][0])).collect()));
        }
        let bins = profile::bin(self.profiles.iter().flat_map(|(_, s)| s.iter().copied()), 0.0, 0.5 * self.dl);
        let rates: Vec<f64> = self.window(now).map(|s| s.q).collect();
        let flow_rate =
            if rates.is_empty() { self.flow_rate(system) } else { rates.iter().sum::<f64>() / rates.len() as f64 };
        let (steady_state, flow_rate_change, force_balance) = self.steady_state(now);
        let g_drive = self.rho * self.body_force;
        let (r, u, n): (Vec<f64>, Vec<f64>, Vec<f64>) = (
            bins.iter().map(|b| b.at).collect(),
            bins.iter().map(|b| b.mean).collect(),
            bins.iter().map(|b| b.n as f64).collect(),
        );
        // LAMMPS's walls put the no-slip surface a fraction of dL beyond the first wall layer,
        // not at R: fit it too, as the no-slip radius R_s in [R, R + dL] (no-slip walls find R).
        let (no_slip_radius, fit) = (0..=SLIP_STEPS)
            .map(|k| self.radius + self.dl * k as f64 / SLIP_STEPS as f64)
            .filter_map(|rs| bingham::fit_pipe(&r, &u, &n, rs, g_drive).map(|f| (rs, f)))
            .min_by(|a, b| a.1.fit_error.total_cmp(&b.1.fit_error))
            .unzip();
        let regime =
            regime::classify(fit.as_ref(), no_slip_radius.unwrap_or(self.radius), complete, steady_state.reached);
        // The flow rate of the fit at the radius it was fitted with.
        let br = no_slip_radius
            .zip(fit.as_ref())
            .map(|(rs, f)| bingham::buckingham_reiner_flow_rate(rs, g_drive, f.yield_stress, f.plastic_viscosity));
        let result = Result {
            profile: bins.iter().map(|b| Bin { r: b.at, u: b.mean, u_std: b.std, n: b.n }).collect(),
            u_max: u.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            u_mean: flow_rate / (std::f64::consts::PI * self.radius * self.radius),
            flow_rate,
            wall_shear_stress: g_drive * self.radius / 2.0,
            driving: g_drive,
            bingham: fit.map(|f| Bingham {
                yield_stress: f.yield_stress,
                plastic_viscosity: f.plastic_viscosity,
                plug_radius: f.plug_radius,
                fit_error: f.fit_error,
                yield_stress_se: f.yield_stress_se,
                plastic_viscosity_se: f.plastic_viscosity_se,
            }),
            no_slip_radius,
            buckingham_reiner_flow_rate: br,
            regime,
            length: self.length,
            samples_averaged: self.profiles.len(),
            fourier_number: self.nu * now / (self.radius * self.radius),
            flow_rate_change,
            force_balance,
            steady_state,
            radius: self.radius,
            walls: self.walls,
        };
        let reference = (self.newtonian && complete).then(|| {
            // Against the instantaneous profile at the end: the series holds at any time.
            let t = system.time();
            let now =
                profile::bin(p.of_kind(Kind::Fluid).map(|i| (Self::radial(p.x[i]), p.v[i][0])), 0.0, 0.5 * self.dl);
            let exact: Vec<f64> = now
                .iter()
                .map(|b| pipe_startup::pipe_startup(b.at, t, self.radius, self.body_force, self.nu))
                .collect();
            let measured: Vec<f64> = now.iter().map(|b| b.mean).collect();
            Reference {
                name: "newtonian start-up pipe Poiseuille (Fourier-Bessel series)".into(),
                error: analytic::relative_l2(&measured, &exact),
            }
        });
        (super::Result::Pipe(result), reference)
    }
}

/// One bin of a velocity profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = PipeBin)]
pub struct Bin {
    /// Mean radius of the bin's samples (m).
    pub r: f64,
    /// Mean axial velocity (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub u: f64,
    /// Its standard deviation (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub u_std: f64,
    /// Samples in the bin.
    pub n: usize,
}

/// A Bingham fit of the profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Bingham {
    /// Yield stress τy (Pa).
    #[serde(deserialize_with = "nan_if_null")]
    pub yield_stress: f64,
    /// Plastic viscosity μp (Pa s).
    #[serde(deserialize_with = "nan_if_null")]
    pub plastic_viscosity: f64,
    /// Plug radius 2τy/G (m).
    #[serde(deserialize_with = "nan_if_null")]
    pub plug_radius: f64,
    /// Relative L2 error of the fit (–).
    #[serde(deserialize_with = "nan_if_null")]
    pub fit_error: f64,
    /// Standard error of τy (Pa), from the fit's linearised covariance at the fitted no-slip
    /// radius (whose own uncertainty it leaves out); null without residual freedom.
    #[serde(default)]
    pub yield_stress_se: Option<f64>,
    /// Standard error of μp (Pa s), as `yield_stress_se`.
    #[serde(default)]
    pub plastic_viscosity_se: Option<f64>,
}

/// The result of a pipe run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(as = PipeResult)]
pub struct Result {
    /// The axial velocity profile, averaged over the last fifth of the run.
    pub profile: Vec<Bin>,
    /// Largest bin velocity (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub u_max: f64,
    /// Mean velocity Q/(πR²) (m/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub u_mean: f64,
    /// Volumetric flow rate Q (m³/s).
    #[serde(deserialize_with = "nan_if_null")]
    pub flow_rate: f64,
    /// Wall shear stress ρ f R / 2 (Pa).
    pub wall_shear_stress: f64,
    /// Driving pressure gradient G = ρ f (Pa/m).
    pub driving: f64,
    /// The Bingham fit, when one fits.
    pub bingham: Option<Bingham>,
    /// The fitted no-slip radius R_s (m).
    pub no_slip_radius: Option<f64>,
    /// Buckingham–Reiner flow rate of the fit (m³/s).
    pub buckingham_reiner_flow_rate: Option<f64>,
    /// The flow regime.
    pub regime: Regime,
    /// The periodic length as built (m).
    pub length: f64,
    /// The radius R the profile is compared with (m): the nominal one; 0 in reports written
    /// before reports named it.
    #[serde(default)]
    pub radius: f64,
    /// The wall model of the run, `no_slip` or `lammps`.
    #[serde(default = "super::walls_of_older_reports")]
    #[schema(value_type = String, example = "no_slip")]
    pub walls: WallModel,
    /// Samples averaged into the profile and flow rate.
    #[serde(default)]
    pub samples_averaged: usize,
    /// Fourier number ν t / R² at the end (–), ν the effective kinematic viscosity: about 0.6
    /// for a Newtonian start-up to come within 2 % of steady flow.
    #[serde(default)]
    pub fourier_number: f64,
    /// dQ/dt over the averaging window, by least squares (m³/s²); null with too few samples.
    #[serde(default)]
    pub flow_rate_change: Option<f64>,
    /// The axial force of the fluid on the wall over the total body force on the fluid,
    /// averaged over the window (–): 1 in steady flow.
    #[serde(default)]
    pub force_balance: Option<f64>,
    /// Whether the flow is steady: the profile fit and regime assume it.
    #[serde(default)]
    pub steady_state: SteadyState,
}

impl Result {
    /// u(r) with the Newtonian and Bingham fits, the plug radius marked.
    fn profile_figure(&self) -> Figure {
        let regime = serde_json::to_value(self.regime).ok().and_then(|v| v.as_str().map(String::from));
        let mut f = Figure::new(
            "profile",
            &format!("Axial velocity profile (regime: {})", regime.unwrap_or_default()),
            Axis::linear("radius r (m)"),
            Axis::linear("axial velocity u (m/s)"),
        );
        f.series.push(Series::xy("measured u(r)", Style::Markers, self.profile.iter().map(|b| (b.r, b.u))));
        let Some(rs) = self.no_slip_radius else { return f };
        let g = self.driving;
        let grid = |n: usize| (0..=n).map(move |k| rs * k as f64 / n as f64);
        // Newtonian: u = G (Rs² − r²)/(4μ), μ by weighted least squares on the bins.
        let shape = |r: f64| (rs * rs - r * r).max(0.0);
        let (num, den) = self.profile.iter().fold((0.0, 0.0), |(a, b), bin| {
            let n = bin.n as f64;
            (a + n * bin.u * shape(bin.r), b + n * shape(bin.r).powi(2))
        });
        if den > 0.0 && num > 0.0 {
            let a = num / den;
            f.series.push(Series::xy(
                &format!("Newtonian fit, μ = {} Pa s", number(g / (4.0 * a))),
                Style::Line,
                grid(100).map(|r| (r, a * shape(r))),
            ));
        }
        if let Some(fit) = self.bingham {
            let (ty, mp) = (fit.yield_stress, fit.plastic_viscosity);
            f.series.push(Series::xy(
                &format!("Bingham fit, τy = {} Pa, μp = {} Pa s", number(ty), number(mp)),
                Style::Dashed,
                grid(100).map(|r| (r, bingham::pipe_profile(r, rs, g, ty, mp))),
            ));
            if fit.plug_radius > 0.0 {
                f.marks.push(Mark::X(fit.plug_radius, format!("plug radius {} m", number(fit.plug_radius))));
            }
        }
        f.marks.push(Mark::X(rs, "no-slip radius".into()));
        f
    }
}

impl Readout for Result {
    fn figure_names(&self) -> Vec<String> {
        vec!["profile".into()]
    }

    fn figure(&self, name: &str) -> Option<Figure> {
        (name == "profile").then(|| self.profile_figure())
    }

    fn tables(&self) -> Tables {
        let finite = |x: f64| x.is_finite().then_some(x);
        let profile = self
            .profile
            .iter()
            .map(|b| ProfileBin { r: b.r, u: finite(b.u), u_std: finite(b.u_std), n: b.n as i64 })
            .collect();
        Tables { profile, ..Tables::default() }
    }

    fn summary(&self) -> Vec<Fact> {
        let regime = serde_json::to_value(self.regime).ok().and_then(|v| v.as_str().map(String::from));
        let mut out = vec![
            Fact::text("regime", regime.unwrap_or_default()),
            Fact::number("u_max", self.u_max, "m/s"),
            Fact::number("u_mean", self.u_mean, "m/s"),
            Fact::number("flow rate", self.flow_rate, "m³/s"),
            Fact::number("wall shear stress", self.wall_shear_stress, "Pa"),
            Fact::number("Fourier number νt/R²", self.fourier_number, ""),
            Fact::text("steady state", self.steady_state.summary()),
        ];
        if let Some(b) = self.force_balance {
            out.push(Fact::number("wall force / body force", b, ""));
        }
        if let Some(dq) = self.flow_rate_change {
            out.push(Fact::number("dQ/dt", dq, "m³/s²"));
        }
        if let Some(b) = self.bingham {
            out.extend([
                Fact::number("yield stress τy", b.yield_stress, "Pa"),
                Fact::number("plastic viscosity μp", b.plastic_viscosity, "Pa s"),
                Fact::number("plug radius", b.plug_radius, "m"),
                Fact::number("Bingham fit error", b.fit_error, ""),
            ]);
        }
        if let Some(q) = self.buckingham_reiner_flow_rate {
            out.push(Fact::number("Buckingham–Reiner flow rate", q, "m³/s"));
        }
        if let Some(rs) = self.no_slip_radius {
            out.push(Fact::number("no-slip radius", rs, "m"));
        }
        out.push(Fact::number("radius", self.radius, "m"));
        out.push(Fact::text("walls", self.walls.name()));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A profiler with a flow history of `q(t)` (m³/s) and the wall taking `balance` of the
    /// body force, for a pipe of R = 1 mm, f = 1 m/s², ν = 1e-6 m²/s.
    fn profiler(q: impl Fn(f64) -> f64, balance: f64) -> Profiler {
        let history = (0..=100).map(|k| k as f64 * 0.01).map(|t| Flow { t, q: q(t), balance }).collect();
        let (radius, body_force, nu) = (1e-3, 1.0, 1e-6);
        Profiler {
            radius,
            length: 1e-3,
            body_force,
            rho: 1000.0,
            nu,
            dl: 2.5e-4,
            t_end: 1.0,
            newtonian: false,
            walls: WallModel::NoSlip,
            every: 1,
            profiles: Vec::new(),
            history,
        }
    }

    #[test]
    fn a_plugged_pipe_is_steady_and_a_drifting_or_unbalanced_one_is_not() {
        // The yield-free flow rate is π R⁴ f/(8ν) = 3.9e-7 m³/s; a plug creeping at 1e-12 m³/s
        // with a jitter of 1e-13 is at rest for the criterion, its wall holding the body force.
        let creeping = profiler(|t| 1e-12 + 1e-13 * (100.0 * t).sin(), 1.0);
        assert!(creeping.steady_state(1.0).0.reached, "{:?}", creeping.steady_state(1.0));
        // Q growing 10 % across the window: not steady, though the force balances.
        let growing = profiler(|t| 1e-7 * (1.0 + 0.5 * t), 1.0);
        assert!(!growing.steady_state(1.0).0.reached);
        // Q steady but the wall holding only 90 % of the body force: not steady.
        let unbalanced = profiler(|_| 1e-7, 0.9);
        let (verdict, _, balance) = unbalanced.steady_state(1.0);
        // The mean of 21 samples of 0.9: a few roundings.
        assert!(!verdict.reached && (balance.unwrap() - 0.9).abs() < 1e-15, "{verdict:?}");
    }

    #[test]
    fn a_pipe_figure_overlays_both_fits_and_marks_the_plug() {
        let (rs, g, ty, mp) = (1e-3, 500.0, 0.05, 1e-3);
        let profile = (0..10)
            .map(|k| {
                let r = rs * k as f64 / 10.0;
                Bin { r, u: bingham::pipe_profile(r, rs, g, ty, mp), u_std: 0.0, n: 10 }
            })
            .collect();
        let result = Result {
            profile,
            u_max: f64::NAN,
            u_mean: f64::NAN,
            flow_rate: f64::NAN,
            wall_shear_stress: g * rs / 2.0,
            driving: g,
            bingham: Some(Bingham {
                yield_stress: ty,
                plastic_viscosity: mp,
                plug_radius: 2.0 * ty / g,
                fit_error: 0.0,
                yield_stress_se: None,
                plastic_viscosity_se: None,
            }),
            no_slip_radius: Some(rs),
            buckingham_reiner_flow_rate: None,
            regime: Regime::Bingham,
            length: 1e-3,
            radius: rs,
            walls: WallModel::NoSlip,
            samples_averaged: 1,
            fourier_number: 1.0,
            flow_rate_change: None,
            force_balance: Some(1.0),
            steady_state: SteadyState::judge("test", Some(0.0), 0.02),
        };
        let svg = result.figure("profile").unwrap().to_svg();
        assert!(svg.contains("Newtonian fit") && svg.contains("Bingham fit, τy = 0.05 Pa"), "{svg}");
        assert!(svg.contains("plug radius 2e-4 m") && svg.contains("regime: bingham"));
        assert!(result.figure("energy").is_none());
    }
}
