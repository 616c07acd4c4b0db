//! Bulk shear: a box with Lees–Edwards boundaries and no walls, the geometry a shear scene
//! takes with `"geometry": {"kind": "lees_edwards", …}` (`docs/model.md` §"Lees–Edwards
//! boundaries").
//!
//! The box is periodic in x, y and z; its image one box length up along y slides along x by
//! γ(t) L_y, the path the scene's drive gives, and its velocity jumps by γ̇(t) L_y. Newton's
//! equations with the streaming force m γ̈ (y − y_c) are the SLLOD equations for the velocity
//! relative to the streaming flow γ̇(t) (y − y_c) e_x, so that homogeneous shear is an exact
//! solution at every frequency and the box-averaged stress ([`virial`](crate::model::virial))
//! is the material's alone: no walls, no gap loading, no inertia correction. The stress read is
//! σ_yx, the x force per area across a plane of normal y (what a plate would feel); the normal
//! stress differences are N1 = σ_xx − σ_yy and N2 = σ_yy − σ_zz.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::setup;
use super::slab::Plates;
use crate::analysis::numbers::numbers;
use crate::model::virial::{Stress, Tensor};
use crate::model::{paper, Domain, Kind, Motion, Particles, Region, System, WallModel};
use crate::plot::svg::{number, Axis, Figure, Series, Style};
use crate::spec::{Checker, LatticeSpec, Spec};
use crate::stability::Plan;

/// Where a bulk run reads its stress (a result's `stress_wall`).
pub const STRESS_READ: &str = "box-averaged σ_yx (Lees–Edwards box), +x";

/// The kind of a bulk geometry: its one value, `lees_edwards`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum BoxKind {
    LeesEdwards,
}

/// A box with Lees–Edwards boundaries: the geometry of bulk shear.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LeesEdwards {
    /// `lees_edwards`.
    pub kind: BoxKind,
    /// Length along the flow, x (m), rounded to whole lattice cells; at least 2.2 h (the
    /// sliding image must be found within one image along x).
    pub length_x: f64,
    /// Length along the gradient, y (m), rounded to whole lattice cells; at least 1.1 h.
    pub length_y: f64,
    /// Length along the vorticity, z (m), rounded to whole lattice cells; at least 1.1 h.
    pub length_z: f64,
}

/// The geometry of a shear scene: plates (the default, no `kind`) or a bulk box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum ShearGeometry {
    Plates(Plates),
    LeesEdwards(LeesEdwards),
}

impl ShearGeometry {
    /// Parses and checks the spec's `geometry`: a bulk box when it names `kind`, plates when
    /// it does not.
    pub fn parse(geometry: &Value, lattice: &LatticeSpec, ck: &mut Checker) -> Option<ShearGeometry> {
        let Some(kind) = geometry.get("kind") else {
            return Plates::parse(geometry, lattice, ck).map(ShearGeometry::Plates);
        };
        if kind != "lees_edwards" {
            ck.fail("geometry.kind", kind, "must be \"lees_edwards\" (a bulk box), or absent for plates");
            return None;
        }
        let b: LeesEdwards = ck.part("geometry", geometry)?;
        for (field, v) in [("geometry.length_y", b.length_y), ("geometry.length_z", b.length_z)] {
            setup::check_periodic(ck, field, v, lattice);
        }
        let shortest = 2.0 * (1.0 + paper::SKIN_PER_H) * lattice.h;
        if setup::whole_cells(b.length_x, lattice.dl) < shortest {
            ck.fail(
                "geometry.length_x",
                b.length_x,
                format!(
                    "must round to at least {shortest:e} m (twice the cutoff plus the skin, whole cells of lattice.dl = {:e}): the sliding image is searched within one image along x",
                    lattice.dl
                ),
            );
        }
        Some(ShearGeometry::LeesEdwards(b))
    }

    /// The periodic lengths as built on `lattice` (m), by their spec fields.
    pub fn periodic_lengths(&self, lattice: &LatticeSpec) -> Vec<(&'static str, f64)> {
        match self {
            ShearGeometry::Plates(p) => p.periodic_lengths(lattice),
            ShearGeometry::LeesEdwards(b) => vec![
                ("geometry.length_x", setup::whole_cells(b.length_x, lattice.dl)),
                ("geometry.length_y", setup::whole_cells(b.length_y, lattice.dl)),
                ("geometry.length_z", setup::whole_cells(b.length_z, lattice.dl)),
            ],
        }
    }

    /// Particles the geometry holds on `lattice`, estimated from its volume.
    pub fn estimated_particles(&self, lattice: &LatticeSpec) -> f64 {
        match self {
            ShearGeometry::Plates(p) => p.estimated_particles(lattice),
            ShearGeometry::LeesEdwards(b) => b.length_x * b.length_y * b.length_z / setup::site_volume(lattice),
        }
    }

    /// The length the shear acts across (m): the plate gap or the box's length along y, as
    /// given (the build rounds it to whole cells).
    pub fn span(&self) -> f64 {
        match self {
            ShearGeometry::Plates(p) => p.gap,
            ShearGeometry::LeesEdwards(b) => b.length_y,
        }
    }

    /// The bulk box, `None` for plates.
    pub fn bulk(&self) -> Option<&LeesEdwards> {
        match self {
            ShearGeometry::Plates(_) => None,
            ShearGeometry::LeesEdwards(b) => Some(b),
        }
    }
}

/// How a bulk shear starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// On the streaming profile: v = γ̇(0) (y − y_c) e_x at t = 0 (the default).
    #[default]
    Affine,
    /// From rest, with the start-up the report shows.
    Rest,
}

/// Checks `drive.start`: only a bulk box takes it.
pub fn check_start(start: Option<Start>, geometry: &ShearGeometry, ck: &mut Checker) {
    if let (Some(s), ShearGeometry::Plates(_)) = (start, geometry) {
        ck.fail("drive.start", serde_json::json!(s), "applies to a lees_edwards geometry only: plates start from rest");
    }
}

/// A built bulk box: its edges (m, whole lattice cells).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Built {
    pub lengths: [f64; 3],
}

impl LeesEdwards {
    /// The system of this box for `spec` at the run `plan`, its image above moving along x by
    /// `path(L_y)`: the path of the strain times the box's built L_y (m). The fluid starts on
    /// the streaming profile of the path's rate at t = 0, or at rest.
    pub fn system(&self, spec: &Spec, plan: &Plan, path: impl Fn(f64) -> Motion, start: Start) -> (System, Built) {
        let dl = spec.lattice.dl;
        let l = [self.length_x, self.length_y, self.length_z].map(|v| setup::whole_cells(v, dl));
        let lattice = setup::lattice(&spec.lattice);
        let (rho0, mass) = (spec.fluid.rho0, lattice.particle_mass(spec.fluid.rho0));
        let motion = path(l[1]);
        let rate = motion.velocity(0.0)[0] / l[1];
        let mid = 0.5 * l[1];
        let mut particles = Particles::default();
        for x in lattice.fill(&Region::Box { lo: [0.0; 3], hi: l }) {
            particles.push(Kind::Fluid, x, mass, rho0);
            if start == Start::Affine {
                let i = particles.len() - 1;
                particles.v[i] = [rate * (x[1] - mid), 0.0, 0.0];
            }
        }
        let domain = Domain { lo: [0.0; 3], hi: l, periodic: [true; 3], sliding: true };
        // No walls: the no-slip extrapolation would have nothing to do.
        let model = crate::model::Model { walls: WallModel::Lammps, ..setup::model(spec, [0.0; 3]) };
        (setup::system(particles, domain, model, motion, plan), Built { lengths: l })
    }
}

/// Samples the box stress tensor every `stride` steps (from step 0).
#[derive(Clone, Debug)]
pub struct TensorSampler {
    stride: u64,
    /// The run's last planned step, always sampled: the last period's fit ends there.
    last: u64,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// The stress at each (Pa).
    pub stress: Vec<Stress>,
}

/// Tensor samples a steady run takes (about): the tensor pass costs several steps' pair pass,
/// so it runs on a stride that keeps it a small part of the run.
const TENSOR_SAMPLES: u64 = 4000;

impl TensorSampler {
    /// A sampler for a run of `steps` steps: `per_period` samples per `period_steps` steps,
    /// or with no period to resolve (`period_steps` = 0) about [`TENSOR_SAMPLES`] in all.
    pub fn new(steps: u64, period_steps: u64, per_period: u64) -> Self {
        let stride = if period_steps > 0 { period_steps / per_period } else { steps / TENSOR_SAMPLES };
        Self { stride: stride.max(1), last: steps, t: Vec::new(), stress: Vec::new() }
    }

    /// Takes the tensor if this step is due (on the stride, or the last planned step), and
    /// returns it.
    pub fn sample(&mut self, system: &System) -> Option<&Stress> {
        if !system.steps().is_multiple_of(self.stride) && system.steps() != self.last {
            return None;
        }
        self.t.push(system.time());
        self.stress.push(system.stress());
        self.stress.last()
    }
}

/// σ_yx (Pa): the shear stress a plate normal to y would feel along x.
pub fn shear(s: &Tensor) -> f64 {
    s[1][0]
}

/// N1 = σ_xx − σ_yy (Pa).
pub fn n1(s: &Tensor) -> f64 {
    s[0][0] - s[1][1]
}

/// N2 = σ_yy − σ_zz (Pa).
pub fn n2(s: &Tensor) -> f64 {
    s[1][1] - s[2][2]
}

/// The stress tensor of a bulk run by term, averaged over the part the scene analyses (Pa,
/// `[a][b]` the force along b across a plane of normal a).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Terms {
    /// The momentum carried by the velocities relative to the streaming flow.
    #[schema(value_type = Vec<Vec<f64>>)]
    pub kinetic: Tensor,
    /// The SPH pressure pairs.
    #[schema(value_type = Vec<Vec<f64>>)]
    pub pressure: Tensor,
    /// The SPH viscous pairs.
    #[schema(value_type = Vec<Vec<f64>>)]
    pub viscous: Tensor,
    /// The elastic pairs.
    #[schema(value_type = Vec<Vec<f64>>)]
    pub elastic: Tensor,
}

/// The box stress over time, downsampled for plots and tables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TensorSeries {
    /// Times (s).
    #[serde(deserialize_with = "numbers")]
    pub t: Vec<f64>,
    /// Imposed strain γ(t) (–).
    #[serde(deserialize_with = "numbers")]
    pub strain: Vec<f64>,
    /// σ_xx, σ_yy, σ_zz (Pa).
    #[serde(deserialize_with = "numbers")]
    pub xx: Vec<f64>,
    #[serde(deserialize_with = "numbers")]
    pub yy: Vec<f64>,
    #[serde(deserialize_with = "numbers")]
    pub zz: Vec<f64>,
    /// σ_yx (Pa): the shear stress.
    #[serde(deserialize_with = "numbers")]
    pub yx: Vec<f64>,
    /// σ_xy (Pa): equal to σ_yx but for the Morris viscous part, which is not symmetric.
    #[serde(deserialize_with = "numbers")]
    pub xy: Vec<f64>,
    /// N1 = σ_xx − σ_yy and N2 = σ_yy − σ_zz (Pa).
    #[serde(deserialize_with = "numbers")]
    pub n1: Vec<f64>,
    #[serde(deserialize_with = "numbers")]
    pub n2: Vec<f64>,
}

/// What a bulk run reports besides its scene's stress and moduli.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Bulk {
    /// The box's edges as built (m).
    pub box_lengths: [f64; 3],
    /// How the run started.
    pub start: Start,
    /// The mean tensor by term over the analysed part (Pa); null without one.
    pub terms: Option<Terms>,
    /// Mean N1 = σ_xx − σ_yy over the analysed part (Pa); null without one.
    pub n1: Option<f64>,
    /// Mean N2 = σ_yy − σ_zz over the analysed part (Pa); null without one.
    pub n2: Option<f64>,
    /// In oscillation, the amplitude of N1's 2ω harmonic over the fitted periods (Pa).
    pub n1_second_harmonic: Option<f64>,
    /// In steady shear, Ψ1 = N1/γ̇² and Ψ2 = N2/γ̇² (Pa s²).
    pub psi1: Option<f64>,
    pub psi2: Option<f64>,
    /// The gap loading |q| = L_y √(ωρ/|η*|) plates of gap L_y would have at this run's
    /// moduli (–): where it is above about 0.5 a plate rheometer would need its inertia
    /// correction, which the bulk box does not. Oscillation only.
    pub plate_gap_loading: Option<f64>,
    /// The tensor over time, about 400 samples.
    pub series: TensorSeries,
}

impl Bulk {
    /// The box as a summary line: its edges and how it started.
    pub fn geometry_fact(&self) -> super::Fact {
        let [x, y, z] = self.box_lengths;
        let start = match self.start {
            Start::Affine => "affine",
            Start::Rest => "rest",
        };
        let [x, y, z] = [x, y, z].map(number);
        super::Fact::text("geometry", format!("Lees–Edwards box {x} × {y} × {z} m, start {start}"))
    }

    /// The report of `sampler`'s samples of a run along strain path `strain(t)` (–), with
    /// the analysed part the samples after `from` (s): `None` analyses none.
    pub fn of(
        built: Built,
        start: Start,
        sampler: &TensorSampler,
        strain: impl Fn(f64) -> f64,
        from: Option<f64>,
    ) -> Bulk {
        let (t, s) = (&sampler.t, &sampler.stress);
        let totals: Vec<Tensor> = s.iter().map(Stress::total).collect();
        let analysed: Vec<usize> = match from {
            Some(from) => (0..t.len()).filter(|&k| t[k] > from).collect(),
            None => Vec::new(),
        };
        let mean = |f: &dyn Fn(usize) -> f64| {
            (!analysed.is_empty()).then(|| analysed.iter().map(|&k| f(k)).sum::<f64>() / analysed.len() as f64)
        };
        let term = |part: fn(&Stress) -> &Tensor| -> Tensor {
            std::array::from_fn(|a| std::array::from_fn(|b| mean(&|k| part(&s[k])[a][b]).unwrap_or(f64::NAN)))
        };
        let terms = (!analysed.is_empty()).then(|| Terms {
            kinetic: term(|s| &s.kinetic),
            pressure: term(|s| &s.pressure),
            viscous: term(|s| &s.viscous),
            elastic: term(|s| &s.elastic),
        });
        let idx: Vec<usize> = setup::sample_indices(t.len(), 400).collect();
        let pick = |f: &dyn Fn(&Tensor) -> f64| idx.iter().map(|&k| f(&totals[k])).collect::<Vec<f64>>();
        Bulk {
            box_lengths: built.lengths,
            start,
            terms,
            n1: mean(&|k| n1(&totals[k])),
            n2: mean(&|k| n2(&totals[k])),
            n1_second_harmonic: None,
            psi1: None,
            psi2: None,
            plate_gap_loading: None,
            series: TensorSeries {
                t: idx.iter().map(|&k| t[k]).collect(),
                strain: idx.iter().map(|&k| strain(t[k])).collect(),
                xx: pick(&|s| s[0][0]),
                yy: pick(&|s| s[1][1]),
                zz: pick(&|s| s[2][2]),
                yx: pick(&shear),
                xy: pick(&|s| s[0][1]),
                n1: pick(&n1),
                n2: pick(&n2),
            },
        }
    }
}

/// The name of a bulk run's tensor figure.
pub const TENSOR_FIGURE: &str = "tensor";

impl Bulk {
    /// The shear stress σ_yx and the normal stress differences N1 and N2 over time.
    pub fn figure(&self) -> Figure {
        let s = &self.series;
        let mut f = Figure::new(
            TENSOR_FIGURE,
            "Box stress (Lees–Edwards): σ_yx, N1 = σ_xx − σ_yy, N2 = σ_yy − σ_zz",
            Axis::linear("time t (s)"),
            Axis::linear("stress (Pa)"),
        );
        for (label, values) in [("σ_yx", &s.yx), ("N1", &s.n1), ("N2", &s.n2)] {
            f.series.push(Series::xy(label, Style::Line, s.t.iter().copied().zip(values.iter().copied())));
        }
        f
    }
}
