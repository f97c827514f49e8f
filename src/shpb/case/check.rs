//! Checking a case: every value in its documented range ([`crate::limits`]), and the values
//! consistent with each other (symmetry, rig, grid, step count).

use super::{Case, CaseError, LoadingKind};
use crate::limits::{self, number as shown, Range};
use crate::mesh::Symmetry;
use crate::signal::setup::Specimen;
use crate::signal::{Setup, SignalError};

impl Case {
    /// The rig of a bar-loaded case as `analyze --setup` reads it: the case's `[bars]`,
    /// `[gauges]`, `[striker]`, `[filter]` and `[pulse]`, and its specimen's nominal diameter
    /// and height.
    pub fn rig(&self) -> Setup {
        Setup {
            bars: self.bars.clone(),
            gauges: self.gauges.clone(),
            specimen: Specimen { diameter: self.specimen.diameter, length: self.specimen.height },
            filter: self.filter.clone(),
            pulse: self.pulse.clone(),
            striker: self.striker.clone(),
        }
    }

    /// The grid spacing `[dx, dy, dz]` in m.
    pub fn grid_spacing(&self) -> Result<[f64; 3], CaseError> {
        if let Some(s) = self.grid.spacing {
            return Ok(s);
        }
        crate::mesh::grid_preset(&self.grid.preset).ok_or_else(|| CaseError::Invalid {
            key: "grid.preset".into(),
            value: format!("{:?}", self.grid.preset),
            allowed: "one of G0, G1, G2, G3, G4, G5, or give grid.spacing = [dx, dy, dz]".into(),
        })
    }

    /// Check every value against its own allowed range (the table of [`crate::limits`], also
    /// in docs/limits.md) and the sizes a single key asks for (`output.snapshots`). Each key
    /// is checked on its own, so a study can check one override on any case; the checks
    /// between keys are [`Case::check_consistency`].
    pub fn validate(&self) -> Result<(), CaseError> {
        check_folder_name("name", &self.name)?;
        let s = &self.specimen;
        in_range(&limits::SPECIMEN_DIAMETER, s.diameter)?;
        in_range(&limits::SPECIMEN_HEIGHT, s.height)?;
        let spacing = self.grid_spacing()?;
        for (axis, h) in ["dx", "dy", "dz"].iter().zip(spacing) {
            let range = &limits::GRID_SPACING;
            check(&format!("grid.spacing.{axis}"), h, range.contains(h), &range.allowed())?;
        }
        self.material.validate_ranges().map_err(material_error)?;
        in_range(&limits::LOADING_VELOCITY, self.loading.velocity)?;
        in_range(&limits::END_TIME, self.loading.end_time)?;
        in_range(&limits::FRICTION, self.contact.friction)?;
        if let Some(k) = self.contact.penalty.value() {
            in_range(&limits::PENALTY, k)?;
        }
        if let Some(dt) = self.time.dt.value() {
            in_range(&limits::TIME_STEP, dt)?;
        }
        if let Some(safety) = self.time.safety.value() {
            in_range(&limits::SAFETY, safety)?;
        }
        in_range(&limits::HISTORY_INTERVAL, self.output.history_interval)?;
        let snapshots = self.output.snapshots;
        if snapshots > limits::MAX_SNAPSHOTS {
            return Err(CaseError::Invalid {
                key: "output.snapshots".into(),
                value: snapshots.to_string(),
                allowed: format!("must be <= {} (one .vtu file each)", limits::MAX_SNAPSHOTS),
            });
        }
        Ok(())
    }

    /// The checks between keys of a valid case ([`Case::validate`] first): the yield and
    /// saturation stresses below Young's modulus, an explicit dt and the history interval
    /// within the end time, at most [`limits::MAX_STEPS`] steps of an explicit dt and
    /// [`limits::MAX_HISTORY_ROWS`] history rows, the grid of a preset specimen
    /// (`check_grid`) and its symmetry (element faces on the mirror planes).
    /// [`Case::from_path`] and [`crate::shpb::ShpbModel::new`] run both.
    pub fn check_consistency(&self) -> Result<(), CaseError> {
        self.material.validate().map_err(material_error)?;
        let end = self.loading.end_time;
        let at_most_end = format!("must be <= loading.end_time = {} s", shown(end));
        if let Some(dt) = self.time.dt.value() {
            check("time.dt", dt, dt <= end, &at_most_end)?;
            check_steps("time.dt", dt, end / dt)?;
        }
        let interval = self.output.history_interval;
        check("output.history_interval", interval, interval <= end, &at_most_end)?;
        let rows = limits::MAX_HISTORY_ROWS as f64;
        let few_rows = format!(
            "must be >= loading.end_time / {rows} = {} s (at most {} history rows, docs/limits.md)",
            shown(end / rows),
            limits::MAX_HISTORY_ROWS
        );
        check("output.history_interval", interval, end / interval <= rows, &few_rows)?;
        let s = &self.specimen;
        if is_mesh_preset(&s.mesh) {
            check_grid(self.grid_spacing()?, [s.diameter, s.height, s.diameter], "the specimen")?;
        }
        self.check_symmetry()?;
        self.check_rig()
    }

    /// A symmetric model of a preset needs element faces on its mirror planes: an even number
    /// of cells across the central block (a mesh file is checked when the model is built).
    fn check_symmetry(&self) -> Result<(), CaseError> {
        let s = &self.specimen;
        let Ok(preset) = s.mesh.parse::<crate::mesh::SpecimenPreset>() else { return Ok(()) };
        if s.symmetry == Symmetry::None || preset.divisions().n.is_multiple_of(2) {
            return Ok(());
        }
        Err(CaseError::Invalid {
            key: "specimen.symmetry".into(),
            value: format!("{:?} with specimen.mesh = {:?}", s.symmetry.name(), s.mesh),
            allowed: "must be \"none\" for B0 and B4, whose central row of elements lies across \
                      the axis; \"half\" and \"quarter\" need element faces on the planes \
                      x = 0 and z = 0 (B1, B2, B3, B5, B6)"
                .into(),
        })
    }

    /// The rig tables (their ranges, and the gauges on their bars), and for a bar-loaded case
    /// the specimen against the bars, the striker's pulse against the incident gauge and the
    /// end time against the far bar ends; a measured pulse only with bars.
    fn check_rig(&self) -> Result<(), CaseError> {
        let rig = self.rig();
        rig.validate().map_err(rig_error)?;
        if self.loading.kind == LoadingKind::Velocity {
            return match &self.loading.incident_pulse {
                None => Ok(()),
                Some(path) => Err(CaseError::Invalid {
                    key: "loading.incident_pulse".into(),
                    value: format!("{path:?}"),
                    allowed: "needs loading.kind = \"bars\" (a velocity-loaded case has no bars)"
                        .into(),
                }),
            };
        }
        let (d, bar) = (self.specimen.diameter, self.bars.diameter);
        let fits = format!(
            "must be <= bars.diameter = {} m: the specimen sits on the bar face",
            shown(bar)
        );
        check("specimen.diameter", d, d <= bar, &fits)?;
        let c0 = rig.wave_speed();
        if self.loading.incident_pulse.is_none() {
            let wave = crate::shpb::bars::IncidentWave::striker(&rig);
            let pulse = wave.duration();
            let round_trip = 2.0 * self.gauges.incident_distance / c0;
            let allowed = format!(
                "gives an incident pulse of {} s ({}), which must be shorter than the round trip 2 d_I / c0 = {} s of gauges.incident_distance, or the pulse overlaps its reflection at the gauge",
                limits::approx(pulse),
                wave.duration_explained(),
                limits::approx(round_trip)
            );
            check("striker.length", self.striker.length, pulse < round_trip, &allowed)?;
        }
        let (limit, reason) = crate::shpb::bars::record_time_limit(&rig);
        let end = self.loading.end_time;
        let allowed = format!(
            "must be below {} s: after that {reason} within the record",
            limits::approx(limit)
        );
        check("loading.end_time", end, end < limit, &allowed)
    }
}

/// A setup check's error as a case error on the keys it names.
fn rig_error(e: SignalError) -> CaseError {
    let filter_key = match &e {
        SignalError::SetupValue { key, value, allowed } => {
            return CaseError::Invalid {
                key: key.clone(),
                value: value.clone(),
                allowed: allowed.clone(),
            };
        }
        SignalError::SetupRule { keys, message } => {
            return CaseError::Rig { keys: keys.clone(), message: message.clone() };
        }
        SignalError::FilterWindow { .. } => Some("filter.window".to_string()),
        SignalError::FilterLimit { key, .. } => Some(format!("filter.{key}")),
        _ => None,
    };
    CaseError::Rig { keys: filter_key.into_iter().collect(), message: e.to_string() }
}

/// A material parameter error as a case error at `material.<name>`.
fn material_error(e: crate::material::ParamError) -> CaseError {
    match e {
        crate::material::ParamError::OutOfRange { name, value, allowed } => {
            CaseError::Invalid { key: format!("material.{name}"), value: shown(value), allowed }
        }
    }
}

/// Check the grid `spacing` (m) against a specimen box of `extent` (m, x y z; `what` names it
/// in messages): no spacing may exceed the specimen's extent along its axis (the specimen would
/// sit inside one cell), and the estimated active grid nodes
/// ([`limits::grid_nodes_estimate`]) must stay within [`limits::MAX_GRID_NODES`].
pub fn check_grid(spacing: [f64; 3], extent: [f64; 3], what: &str) -> Result<(), CaseError> {
    for (d, axis) in ["dx", "dy", "dz"].iter().enumerate() {
        if spacing[d] > extent[d] {
            return Err(CaseError::Invalid {
                key: format!("grid.spacing.{axis}"),
                value: shown(spacing[d]),
                allowed: format!(
                    "must be <= the extent of {what} along {} ({} m): coarser, the whole specimen sits in one grid cell",
                    ["x", "y", "z"][d],
                    shown(extent[d])
                ),
            });
        }
    }
    let nodes = limits::grid_nodes_estimate(extent, spacing);
    if nodes > limits::MAX_GRID_NODES {
        return Err(CaseError::Invalid {
            key: "grid.spacing".into(),
            value: format!("[{}, {}, {}]", shown(spacing[0]), shown(spacing[1]), shown(spacing[2])),
            allowed: format!(
                "gives about {} grid nodes for {what} ({} × {} × {} m, x and z doubled for barrelling); at most {} are allowed (64 bytes each per thread, docs/limits.md): use a coarser grid",
                limits::approx(nodes),
                shown(extent[0]),
                shown(extent[1]),
                shown(extent[2]),
                shown(limits::MAX_GRID_NODES)
            ),
        });
    }
    Ok(())
}

/// Refuse more than [`limits::MAX_STEPS`] time steps (`steps` = end time / dt).
fn check_steps(key: &str, dt: f64, steps: f64) -> Result<(), CaseError> {
    let allowed = format!(
        "gives {} time steps to loading.end_time; at most {} are allowed (docs/limits.md)",
        limits::approx(steps),
        shown(limits::MAX_STEPS)
    );
    check(key, dt, steps <= limits::MAX_STEPS, &allowed)
}

/// A case or study name becomes a folder name (`results/<name>`): one plain, non-empty path
/// component, so that no name can write outside the results folder. The one rule for `run`,
/// `sweep` and `run-case`.
pub fn check_folder_name(key: &str, name: &str) -> Result<(), CaseError> {
    let plain = !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.chars().any(|c| c.is_control() || is_invisible_format(c))
        && name.len() <= 255;
    if plain {
        return Ok(());
    }
    Err(CaseError::Invalid {
        key: key.into(),
        value: format!("{name:?}"),
        allowed: "must be a plain, non-empty folder name (no '/', '\\', '..', control or direction-override characters; at most 255 bytes)"
            .into(),
    })
}

/// Bidirectional overrides, isolates and marks and zero-width characters: they make a name
/// display as another.
fn is_invisible_format(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{061C}' | '\u{FEFF}')
}

/// True for the mesh preset names `B0`…`B6`.
pub fn is_mesh_preset(name: &str) -> bool {
    matches!(name, "B0" | "B1" | "B2" | "B3" | "B4" | "B5" | "B6")
}

/// `range.key = value` must lie in `range`.
fn in_range(range: &Range, value: f64) -> Result<(), CaseError> {
    check(range.key, value, range.contains(value), &range.allowed())
}

fn check(key: &str, value: f64, ok: bool, allowed: &str) -> Result<(), CaseError> {
    if ok {
        return Ok(());
    }
    Err(CaseError::Invalid { key: key.into(), value: shown(value), allowed: allowed.into() })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rig value out of its range becomes the case's keyed range error, a rule between rig
    /// keys the case's rig error on those keys.
    #[test]
    fn rig_errors_keep_the_setup_keys() {
        let mut case = Case::default();
        case.striker.velocity = 500.0;
        match case.check_rig() {
            Err(CaseError::Invalid { key, value, allowed }) => {
                assert_eq!(key, "striker.velocity");
                assert_eq!(value, "500");
                assert_eq!(allowed, limits::STRIKER_VELOCITY.allowed());
            }
            other => panic!("expected the striker's range error, got {other:?}"),
        }
        let mut case = Case::default();
        case.bars.transmitted_length = Some(0.5);
        case.gauges.transmitted_distance = 0.6;
        match case.check_rig() {
            Err(CaseError::Rig { keys, .. }) => {
                assert_eq!(keys, ["gauges.transmitted_distance", "bars.transmitted_length"]);
            }
            other => panic!("expected the gauge-on-its-bar rule, got {other:?}"),
        }
        let mut case = Case::default();
        case.filter.window = 30;
        match case.check_rig() {
            Err(CaseError::Rig { keys, .. }) => assert_eq!(keys, ["filter.window"]),
            other => panic!("expected the filter window's rule, got {other:?}"),
        }
    }
}
