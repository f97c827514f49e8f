//! The SHPB model (section 3.3, Fig. 6): the specimen between the fixed transmission surface
//! s_t (plane y = y_min, normal +y) and the incident surface s_i (starting at y = y_max, moving
//! in −y at the loading velocity), with the forces f_i, f_t and f_a of Eq. 14.
//!
//! With `loading.kind = "bars"` both planes are the ends of elastic bars instead
//! (`super::bars`): their motion follows from their contact forces, and the model keeps the
//! bar waves and the gauge records.

use super::bars::{record_samples, record_span, BarLoading, IncidentWave};
use super::case::{Case, CaseError, LoadingKind, PenaltyBound};
use super::summary::{HistoryRow, SpringWatch};
pub use super::time_step::SPRING_CHECK_STEPS;
use super::time_step::{StableTimeStep, CONTACT_BAND, STEP_COUNT_SLACK};
pub use super::warnings::DOMAIN_CELL_RATIO;
use super::warnings::{resolution_warning, spring_watch_warning};
use crate::limits;
use crate::mesh::{HexMesh, Symmetry};
use crate::mpm::stability::{nodal_spring_step, with_grid};
use crate::mpm::{
    Contact, Grid, ImpedanceDrive, Particles, PenaltyLaw, RigidPlane, Solver, Unstable,
};
use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

/// Index of the transmission surface s_t among the contact planes.
pub const TRANSMISSION: usize = 0;
/// Index of the incident surface s_i among the contact planes.
pub const INCIDENT: usize = 1;

/// The validated material law of `case` (a bad `[material]` value is a case error).
pub(crate) fn built_material(
    case: &Case,
) -> Result<Box<dyn crate::material::Material>, ModelError> {
    Ok(case.material.build().map_err(|e| CaseError::Invalid {
        key: "material".into(),
        value: format!("{:?}", case.material),
        allowed: e.to_string(),
    })?)
}

/// Why a model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A bad case value.
    #[error(transparent)]
    Case(#[from] CaseError),
    /// The mesh could not be made or read.
    #[error("specimen mesh: {0}")]
    Mesh(#[from] crate::mesh::MeshError),
    /// A mesh element cannot be a particle domain.
    #[error("specimen mesh element {element}: {source}")]
    Domain {
        /// Element index.
        element: usize,
        /// Reason.
        source: crate::mpm::cpdi::DomainError,
    },
    /// A bar-loaded case names a measured incident pulse, but none was given to the model.
    #[error("loading.incident_pulse = {0:?}: the model was built without the pulse (read it and use ShpbModel::with_incident)")]
    PulseNotGiven(String),
    /// The measured incident pulse lasts so long that it overlaps its reflection at the gauge.
    #[error("loading.incident_pulse: the pulse lasts {duration:e} s, but it must be shorter than the round trip 2 d_I / c0 = {round_trip:e} s of gauges.incident_distance, or it overlaps its reflection at the gauge")]
    PulseTooLong {
        /// The pulse's duration, s.
        duration: f64,
        /// The round trip, s.
        round_trip: f64,
    },
    /// The run would take more time steps or material-point steps than the documented limit
    /// ([`crate::limits::MAX_STEPS`], [`crate::limits::MAX_POINT_STEPS`]); nothing ran.
    #[error("the run needs about {} {what} (loading.end_time = {end_time:e} s / dt = {} s{points}); at most {limit:e} are allowed (docs/limits.md): {hint}", limits::approx(*.estimate), limits::approx(*.dt))]
    TooCostly {
        /// What was counted, e.g. `time steps`.
        what: &'static str,
        /// The estimate.
        estimate: f64,
        /// The limit.
        limit: f64,
        /// The simulated time, s.
        end_time: f64,
        /// The time step, s.
        dt: f64,
        /// `, × N material points` for point-steps, else empty.
        points: String,
        /// What to change.
        hint: &'static str,
    },
    /// The gauge records would hold more samples than [`crate::limits::MAX_RECORD_SAMPLES`];
    /// nothing ran.
    #[error("the gauge records need about {} samples (a record of {} s / gauges.sample_interval = {interval:e} s); at most {limit:e} are allowed (docs/limits.md): raise gauges.sample_interval, bring the gauges (gauges.incident_distance, gauges.transmitted_distance) closer to the specimen or shorten loading.end_time", limits::approx(*.samples), limits::approx(*.span))]
    RecordTooLong {
        /// Samples per record.
        samples: f64,
        /// The limit.
        limit: f64,
        /// The record's span, s.
        span: f64,
        /// The sampling interval, s.
        interval: f64,
    },
    /// A fixed time step above the stable limit.
    #[error("time.dt = {dt:e} s exceeds the stable time step {stable:e} s (grid CFL and penalty limit); use a smaller dt or dt = \"auto\"")]
    UnstableTimeStep {
        /// The requested step, s.
        dt: f64,
        /// The stable limit, s.
        stable: f64,
    },
}

/// A ready-to-run SHPB simulation.
pub struct ShpbModel {
    /// The solver with specimen, grid, material and the two rigid planes.
    pub solver: Solver,
    /// Initial cross-section area `A0 = V0 / l0` of the whole specimen, m².
    pub area0: f64,
    /// The mirror planes of the model (`specimen.symmetry`): forces and energies of the
    /// modelled part times [`Symmetry::copies`] are the whole specimen's.
    pub symmetry: Symmetry,
    /// Initial specimen height `l0`, m.
    pub height0: f64,
    /// Time-step limits.
    pub stable_dt: StableTimeStep,
    /// Number of steps to reach the end time.
    pub n_steps: usize,
    /// The bars of a bar-loaded case (`None`: the paper's prescribed velocity).
    pub bars: Option<BarLoading>,
    /// What the case asks of the method that it may not deliver (the run goes ahead; the CLI
    /// prints these and summary.json keeps them).
    pub warnings: Vec<String>,
    /// The lowest stable step of the contact springs in contact so far (`None` until a spring
    /// holds at a check).
    pub spring_step: Option<SpringWatch>,
}

/// How far the grid may reach beyond the specimen's box, in specimen sizes each way: a corner
/// beyond it means the run has blown up.
pub const GRID_REACH: f64 = 3.0;

/// Relative round-off tolerated when a specimen as wide as the bars is checked against them.
const BAR_FIT_TOLERANCE: f64 = 1e-9;

/// Points per chunk of the history row's sums (fixed, so the sums do not depend on the threads).
const RECORD_CHUNK: usize = 1024;

impl ShpbModel {
    /// Build the model of `case` on the specimen `mesh` (axis along y); a bar-loaded case is
    /// driven by its striker (a case with a measured pulse needs [`ShpbModel::with_incident`]).
    pub fn new(case: &Case, mesh: &HexMesh) -> Result<ShpbModel, ModelError> {
        Self::with_incident(case, mesh, None)
    }

    /// [`ShpbModel::new`], with the measured incident pulse of a bar-loaded case and the time of
    /// its first sample (s), as [`IncidentWave::measured`] reads them from the pulse file.
    pub fn with_incident(
        case: &Case,
        mesh: &HexMesh,
        measured: Option<(IncidentWave, f64)>,
    ) -> Result<ShpbModel, ModelError> {
        case.validate()?;
        case.check_consistency()?;
        let material = built_material(case)?;
        let symmetry = case.specimen.symmetry;
        let part = crate::mesh::symmetric_part(mesh, symmetry)?;
        let particles =
            Particles::from_mesh(&part.mesh, material.as_ref()).map_err(|(element, source)| {
                ModelError::Domain { element: part.whole_element(element), source }
            })?;
        let extent = Extent::of(&particles, symmetry);
        let spacing = Vector3::from(case.grid_spacing()?);
        let limits = grid_limits(extent.lo, extent.hi);
        let modulus = material.p_wave_modulus();
        let auto = super::penalty::auto_penalty(modulus, extent.size);
        let stiff = case.contact.penalty.value().unwrap_or(auto);
        check_size(&case.grid_spacing()?, extent.whole_lo, extent.hi, stiff, auto, case)?;
        let grid_limit = spacing.min() / (modulus / material.density()).sqrt();
        let stable_dt = StableTimeStep {
            grid: grid_limit,
            penalty: penalty_limit(
                case,
                &particles,
                Grid::new(spacing, limits),
                &extent,
                stiff,
                grid_limit,
            ),
        };
        let (n_steps, dt) = time_steps(case, &stable_dt, particles.len())?;
        let bars = bar_loading(case, measured, n_steps)?;
        let n = particles.len();
        let mut grid = Grid::new(spacing, limits);
        grid.set_mirror(symmetry.mirror_axes());
        let mut solver = Solver::new(particles, grid, material, dt);
        solver.contact =
            Some(plane_contact(case, &extent, bars.as_ref(), stiff, n, symmetry.copies()));
        let rig = bars.iter().flat_map(|b| b.setup.warnings());
        let warnings =
            resolution_warning(extent.size, spacing.min()).into_iter().chain(rig).collect();
        Ok(ShpbModel {
            solver,
            area0: symmetry.copies() * extent.volume0 / extent.height0,
            symmetry,
            height0: extent.height0,
            stable_dt,
            n_steps,
            bars,
            warnings,
            spring_step: None,
        })
    }

    /// One time step: with bars, the incident bar's load at the step's end time is set on s_i
    /// first, and the faces are recorded after it; every [`SPRING_CHECK_STEPS`] steps the
    /// contact springs' stable step is checked ([`SpringWatch`]).
    pub fn step(&mut self) -> Result<(), Unstable> {
        self.step_loaded()?;
        if self.solver.steps.is_multiple_of(SPRING_CHECK_STEPS) {
            self.watch_springs();
        }
        Ok(())
    }

    /// Check the contact springs' stable step now ([`SpringWatch`]): keep the lowest, and warn
    /// the first time the step exceeds it.
    fn watch_springs(&mut self) {
        let Some(springs) = self.solver.spring_step_now() else { return };
        let (step, dt, at) =
            (with_grid(springs, self.stable_dt.grid), self.solver.dt, self.solver.time);
        let lowest = self.spring_step.map_or(f64::INFINITY, |w| w.lowest_s);
        if step >= lowest {
            return;
        }
        if step < dt && lowest >= dt {
            self.warnings.push(spring_watch_warning(dt, step, at));
        }
        self.spring_step = Some(SpringWatch { lowest_s: step, at_s: at });
    }

    /// [`ShpbModel::step`] without the springs' check: the loading chosen when the model was
    /// built, the prescribed velocity of s_i or the bars, steps the solver.
    fn step_loaded(&mut self) -> Result<(), Unstable> {
        match &mut self.bars {
            None => self.solver.step(),
            Some(bars) => step_between_bars(&mut self.solver, bars, self.symmetry.copies()),
        }
    }

    /// The forces and kinematics now.
    pub fn record(&self) -> HistoryRow {
        let s = &self.solver;
        let p = &s.particles;
        let contact = s.contact.as_ref();
        let normal_force = |k: usize| {
            contact.map_or(0.0, |c| -c.reaction(k).dot(&c.planes[k].normal.into_inner()))
        };
        // Per chunk of points (in parallel), then over the chunks in order: the same bits for
        // any thread count. Σ σ_yy v, Σ v, elastic and plastic energy.
        let chunk = |range: std::ops::Range<usize>| {
            range.fold([0.0; 4], |[sv, v, e, w], i| {
                let (vol, v0) = (p.volume(i), p.domain[i].volume);
                let elastic = v0 * s.material.stored_energy(&p.state[i]);
                [
                    sv + p.stress[i][(1, 1)] * vol,
                    v + vol,
                    e + elastic,
                    w + v0 * p.state[i].plastic_work,
                ]
            })
        };
        let chunks: Vec<[f64; 4]> = (0..p.len().div_ceil(RECORD_CHUNK))
            .into_par_iter()
            .map(|c| chunk(c * RECORD_CHUNK..((c + 1) * RECORD_CHUNK).min(p.len())))
            .collect();
        let [sv, v, elastic, plastic] =
            chunks.iter().fold([0.0; 4], |a, b| std::array::from_fn(|k| a[k] + b[k]));
        let height = contact.map_or(self.height0, |c| {
            c.origin(INCIDENT, s.time).y - c.origin(TRANSMISSION, s.time).y
        });
        let whole = self.symmetry.copies();
        HistoryRow {
            time_s: s.time,
            f_i_n: whole * normal_force(INCIDENT),
            f_t_n: whole * normal_force(TRANSMISSION),
            f_a_n: -self.area0 * sv / v, // Eq. 14, compression positive
            displacement_m: self.height0 - height,
            height_m: height,
            kinetic_energy_j: whole * p.kinetic_energy(),
            max_radius_m: s.corners().map_or_else(|| max_radius(p), placed_max_radius),
            elastic_energy_j: whole * elastic,
            plastic_dissipation_j: whole * plastic,
            contact_energy_j: whole * contact.map_or(0.0, Contact::penalty_energy),
            mean_temperature_k: p.mean_temperature(),
            max_temperature_k: p.state.iter().map(|s| s.temperature).fold(f64::NAN, f64::max),
            bars: self.bars.as_ref().map(|b| b.now),
        }
    }
}

/// One step of `s` between the `bars` (the model a `1 / copies` share): the incident bar's load
/// at the step's end time is set on s_i first, and the faces are recorded after it.
fn step_between_bars(s: &mut Solver, bars: &mut BarLoading, copies: f64) -> Result<(), Unstable> {
    let (t, dt) = (s.time + s.dt, s.dt);
    let Some(contact) = &mut s.contact else { return s.step() };
    if let Some(drive) = contact.drive_mut(INCIDENT) {
        drive.load = bars.incident_load(t) / copies;
    }
    s.step()?;
    let Some(c) = &s.contact else { return Ok(()) };
    if let (Some(incident), Some(transmitted)) = (c.drive(INCIDENT), c.drive(TRANSMISSION)) {
        bars.observe(s.time, dt, &share(*incident, copies), &share(*transmitted, copies));
    }
    Ok(())
}

/// The initial volume `V0` (m³) and height `l0` (m) of `particles` (the modelled part with
/// `specimen.symmetry`): the volume of the domains and the extent of their corners along y
/// (`A0 = V0 / l0`).
pub(crate) fn specimen_size(particles: &Particles) -> (f64, f64) {
    let [lo, hi] = particles.corner_bounds();
    let volume0: f64 = particles.domain.iter().map(|d| d.volume).sum();
    (volume0, hi.y - lo.y)
}

/// The bars of a bar-loaded `case`, driven by its striker or by the `measured` pulse (and the
/// time of its first sample); `None` for the paper's prescribed velocity.
fn bar_loading(
    case: &Case,
    measured: Option<(IncidentWave, f64)>,
    n_steps: usize,
) -> Result<Option<BarLoading>, ModelError> {
    if case.loading.kind != LoadingKind::Bars {
        return Ok(None);
    }
    let rig = case.rig();
    let (incident, origin) = match (measured, &case.loading.incident_pulse) {
        (Some(m), _) => m,
        (None, None) => super::bars::striker_wave(&rig),
        (None, Some(path)) => return Err(ModelError::PulseNotGiven(path.clone())),
    };
    let round_trip = 2.0 * rig.gauges.incident_distance / rig.wave_speed();
    let duration = incident.duration();
    if duration >= round_trip {
        return Err(ModelError::PulseTooLong { duration, round_trip });
    }
    let (span, interval) = record_span(&rig, origin, case.loading.end_time);
    let samples = record_samples(span, interval);
    if samples.is_nan() || samples > limits::MAX_RECORD_SAMPLES {
        let limit = limits::MAX_RECORD_SAMPLES;
        return Err(ModelError::RecordTooLong { samples, limit, span, interval });
    }
    Ok(Some(BarLoading::new(&rig, incident, origin, n_steps)))
}

/// The specimen's extent against the specimen-size range (a mesh file in mm is 1000 × too
/// large) and, between bars, against the bars' diameter, the grid against the specimen
/// ([`crate::shpb::case::check_grid`]) and an explicit penalty against the automatic one `auto`
/// ([`crate::limits::PENALTY_FACTOR`]).
fn check_size(
    spacing: &[f64; 3],
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    penalty: f64,
    auto: f64,
    case: &Case,
) -> Result<(), CaseError> {
    let extent = hi - lo;
    for (d, range) in
        [limits::SPECIMEN_DIAMETER, limits::SPECIMEN_HEIGHT, limits::SPECIMEN_DIAMETER]
            .iter()
            .enumerate()
    {
        if !range.contains(extent[d]) {
            return Err(CaseError::Invalid {
                key: "specimen.mesh".into(),
                value: format!("{:?}", case.specimen.mesh),
                allowed: format!(
                    "the mesh spans {} m along {}, which {} (coordinates are read as m: a mesh in mm is 1000 × too large)",
                    limits::number(extent[d]),
                    ["x", "y", "z"][d],
                    range.allowed()
                ),
            });
        }
    }
    if case.loading.kind == LoadingKind::Bars {
        check_within_bars(case, extent)?;
    }
    crate::shpb::case::check_grid(*spacing, extent.into(), "the specimen mesh")?;
    if case.contact.penalty.value().is_some() && !limits::PENALTY_FACTOR.contains(penalty / auto) {
        return Err(CaseError::Invalid {
            key: "contact.penalty".into(),
            value: limits::number(penalty),
            allowed: format!(
                "is {} × the automatic penalty (λ + 2μ) · point size = {} N/m of this case; the factor {}",
                limits::approx(penalty / auto),
                limits::approx(auto),
                limits::PENALTY_FACTOR.allowed()
            ),
        });
    }
    Ok(())
}

/// Refuse a specimen whose mesh spans more across the axis (x, z; `extent` is its box's size,
/// m) than `bars.diameter`: the specimen sits on the bar face. The mesh's real extent, not the
/// nominal `specimen.diameter` (a mesh file has its own size).
pub(crate) fn check_within_bars(case: &Case, extent: Vector3<f64>) -> Result<(), CaseError> {
    let across = extent.x.max(extent.z);
    if across <= case.bars.diameter * (1.0 + BAR_FIT_TOLERANCE) {
        return Ok(());
    }
    Err(CaseError::Invalid {
        key: "specimen.mesh".into(),
        value: format!("{:?}", case.specimen.mesh),
        allowed: format!(
            "the mesh spans {} m across (x, z), which must be <= bars.diameter = {} m: the specimen sits on the bar face",
            limits::number(across),
            limits::number(case.bars.diameter)
        ),
    })
}

/// Refuse a run beyond [`limits::MAX_STEPS`] time steps or [`limits::MAX_POINT_STEPS`]
/// material-point steps, before it starts.
fn check_cost(end_time: f64, dt: f64, points: usize) -> Result<(), ModelError> {
    let steps = (end_time / dt).ceil();
    // A NaN estimate (impossible after validate) counts as too costly.
    if steps.is_nan() || steps > limits::MAX_STEPS {
        return Err(ModelError::TooCostly {
            what: "time steps",
            estimate: steps,
            limit: limits::MAX_STEPS,
            end_time,
            dt,
            points: String::new(),
            hint: "shorten loading.end_time, coarsen the grid, or check the material (a stiff or light material shrinks the stable time step)",
        });
    }
    let point_steps = steps * points as f64;
    if point_steps.is_nan() || point_steps > limits::MAX_POINT_STEPS {
        return Err(ModelError::TooCostly {
            what: "material-point steps",
            estimate: point_steps,
            limit: limits::MAX_POINT_STEPS,
            end_time,
            dt,
            points: format!(", × {points} material points"),
            hint: "use a coarser mesh or a shorter loading.end_time",
        });
    }
    Ok(())
}

/// `drive` with its load, impedance and force times `factor`: the same motion of the plane
/// under `factor` times the contact force (a part of a symmetric model, or the whole again).
fn share(drive: ImpedanceDrive, factor: f64) -> ImpedanceDrive {
    ImpedanceDrive {
        load: drive.load * factor,
        impedance: drive.impedance * factor,
        force: drive.force * factor,
        ..drive
    }
}

/// s_t: the plane y = y_min, normal +y, fixed; s_i: y = y_max at t = 0, normal −y, moving at
/// `velocity` (m/s) towards s_t.
pub(crate) fn shpb_planes(y_min: f64, y_max: f64, velocity: f64) -> Vec<RigidPlane> {
    let plane = |y: f64, ny: f64, vy: f64| RigidPlane {
        origin0: Vector3::new(0.0, y, 0.0),
        normal: Unit::new_normalize(Vector3::new(0.0, ny, 0.0)),
        velocity: Vector3::new(0.0, vy, 0.0),
    };
    vec![plane(y_min, 1.0, 0.0), plane(y_max, -1.0, -velocity)]
}

/// The modelled part's extent and size at the start.
struct Extent {
    /// Lowest corner of the part's domains, m.
    lo: Vector3<f64>,
    /// Highest corner of the part's domains, m.
    hi: Vector3<f64>,
    /// Lowest corner of the whole specimen (the part mirrored at its symmetry planes), m.
    whole_lo: Vector3<f64>,
    /// The part's volume V0, m³.
    volume0: f64,
    /// The specimen's height, m.
    height0: f64,
    /// The material-point size: the cube root of the mean domain volume, m.
    size: f64,
}

impl Extent {
    fn of(particles: &Particles, symmetry: Symmetry) -> Extent {
        let [lo, hi] = particles.corner_bounds();
        let axes = symmetry.mirror_axes();
        let whole_lo = Vector3::from_fn(|d, _| if axes[d] { -hi[d] } else { lo[d] });
        let (volume0, height0) = specimen_size(particles);
        let size = (volume0 / particles.len() as f64).cbrt();
        Extent { lo, hi, whole_lo, volume0, height0, size }
    }
}

/// The penalty's stable step (`contact.penalty_bound`): the contact springs' bound on the nodal
/// masses of `grid` with the grid's term `grid_limit` (s), or the lightest point on its spring.
fn penalty_limit(
    case: &Case,
    particles: &Particles,
    mut grid: Grid,
    extent: &Extent,
    stiff: f64,
    grid_limit: f64,
) -> f64 {
    let points = case.contact.points;
    let m_min = particles.mass.iter().copied().fold(f64::INFINITY, f64::min);
    let point_limit = points.penalty_time_step(m_min, stiff);
    match case.contact.penalty_bound {
        PenaltyBound::Nodal => {
            let planes = shpb_planes(extent.lo.y, extent.hi.y, 0.0);
            let ends = (CONTACT_BAND * extent.size, extent.volume0 / extent.height0);
            let springs = nodal_spring_step(particles, &mut grid, &planes, (points, stiff), ends);
            springs.map_or(point_limit, |s| with_grid(s, grid_limit))
        }
        PenaltyBound::Points => point_limit,
    }
}

/// The number of steps and the step (s) that end exactly at `loading.end_time`: the case's
/// `time.dt` if stable, else the automatic step.
fn time_steps(
    case: &Case,
    stable_dt: &StableTimeStep,
    points: usize,
) -> Result<(usize, f64), ModelError> {
    let dt_target = match case.time.dt.value() {
        Some(dt) if dt > stable_dt.limit() => {
            return Err(ModelError::UnstableTimeStep { dt, stable: stable_dt.limit() })
        }
        Some(dt) => dt,
        None => stable_dt.step(case.time.safety, case.contact.points),
    };
    let end = case.loading.end_time;
    check_cost(end, dt_target, points)?;
    let n_steps = (end / dt_target * (1.0 - STEP_COUNT_SLACK)).ceil().max(1.0) as usize;
    Ok((n_steps, end / n_steps as f64))
}

/// The penalty contact on the two planes at the specimen's faces: s_i moving at
/// `loading.velocity`, or both driven by the bars (each a `1 / copies` share of the whole).
fn plane_contact(
    case: &Case,
    extent: &Extent,
    bars: Option<&BarLoading>,
    stiff: f64,
    n: usize,
    copies: f64,
) -> Contact {
    let law = PenaltyLaw { penalty: stiff, friction: case.contact.friction };
    let velocity = if bars.is_some() { 0.0 } else { case.loading.velocity };
    let planes = shpb_planes(extent.lo.y, extent.hi.y, velocity);
    let bound = super::penalty::penetration_bound(extent.size);
    let mut contact = Contact::new(planes, law, case.contact.points, bound, n);
    if let Some(bars) = bars {
        contact.set_drive(INCIDENT, share(bars.drive(true, 0.0), 1.0 / copies));
        contact.set_drive(TRANSMISSION, share(bars.drive(false, 0.0), 1.0 / copies));
    }
    contact
}

/// The region the grid may cover: the specimen's box grown by [`GRID_REACH`] times its size
/// each way.
fn grid_limits(lo: Vector3<f64>, hi: Vector3<f64>) -> [Vector3<f64>; 2] {
    let size = (hi - lo).max();
    [lo.add_scalar(-GRID_REACH * size), hi.add_scalar(GRID_REACH * size)]
}

/// Largest distance of a domain corner from the loading axis (x = z = 0), m.
pub fn max_radius(p: &Particles) -> f64 {
    // A max-reduction is exact, so independent of the split.
    (0..p.len()).into_par_iter().map(|i| radius2(&p.corners(i))).reduce(|| 0.0, f64::max).sqrt()
}

/// [`max_radius`] of corners already placed ([`Solver::corners`]), m.
fn placed_max_radius(corners: &[[Vector3<f64>; 8]]) -> f64 {
    corners.par_iter().map(radius2).reduce(|| 0.0, f64::max).sqrt()
}

/// The largest squared distance of `corners` from the loading axis, m².
fn radius2(corners: &[Vector3<f64>; 8]) -> f64 {
    corners.iter().map(|c| c.x * c.x + c.z * c.z).fold(0.0, f64::max)
}

/// Run `model` to its end time, calling `observe(model)` after every step. Stops at the first
/// instability.
pub fn run(model: &mut ShpbModel, mut observe: impl FnMut(&ShpbModel)) -> Result<(), Unstable> {
    observe(model);
    for _ in 0..model.n_steps {
        model.step()?;
        observe(model);
    }
    Ok(())
}
