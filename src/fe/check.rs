//! What the referee models: the options' ranges, the loading and the law it can represent,
//! and a specimen mesh file as the cylinder of its extent.

use super::{FeError, FeOptions};
use crate::material::{RateLaw, ThermalLaw};
use crate::mesh::HexMesh;
use crate::shpb::case::LoadingKind;
use crate::shpb::Case;

/// The options and the case within what the referee models.
pub(super) fn check_options(case: &Case, options: &FeOptions) -> Result<(), FeError> {
    check_law(case)?;
    if case.loading.kind != LoadingKind::Velocity {
        return Err(FeError::Unsupported(
            "loading.kind = \"bars\": the referee models the paper's loading only (s_i at loading.velocity, s_t fixed)".into(),
        ));
    }
    let max = crate::limits::MAX_FE_RADIAL_ELEMENTS;
    if options.radial_elements < 2 || options.radial_elements > max {
        return Err(FeError::Unsupported(format!(
            "--elements {} must be >= 2 and <= {max}",
            options.radial_elements
        )));
    }
    let range = &crate::limits::FE_GRADING;
    if !range.contains(options.grading) {
        return Err(FeError::Unsupported(format!(
            "--grading {}: {}",
            options.grading,
            range.allowed()
        )));
    }
    let max = crate::limits::MAX_FE_INCREMENTS;
    if options.increments < 10 || options.increments > max {
        return Err(FeError::Unsupported(format!(
            "--increments {} must be >= 10 and <= {max}",
            options.increments
        )));
    }
    Ok(())
}

/// Refuse a law the quasi-static, isothermal referee cannot represent: a strain-rate factor
/// (its load increments carry no physical time, and `*PLASTIC` is rate-independent) and
/// thermal softening (no heat equation: the adiabatic heating the case's law softens with is
/// not modelled).
fn check_law(case: &Case) -> Result<(), FeError> {
    let m = &case.material;
    if m.plasticity && m.rate_law != RateLaw::None {
        return Err(FeError::Unsupported(format!(
            "material.rate_law = \"{}\": the referee is quasi-static (its load increments have no physical time, its *PLASTIC table no rate), so it cannot represent a strain-rate law; refer the rate-independent law (remove material.rate_law) or compare at one rate yourself",
            law_name(&m.rate_law)
        )));
    }
    if m.plasticity && m.thermal_law != ThermalLaw::None {
        return Err(FeError::Unsupported(format!(
            "material.thermal_law = \"{}\": the referee is isothermal (no adiabatic heating), so it cannot represent thermal softening; refer the law without it (remove material.thermal_law)",
            law_name(&m.thermal_law)
        )));
    }
    Ok(())
}

/// The case-file name of a law key's value (`johnson_cook`).
fn law_name<T: serde::Serialize>(law: &T) -> String {
    serde_json::to_value(law).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Largest relative difference of a specimen mesh's x and z extents, and of its volume from
/// that of the cylinder of its extent, that the axisymmetric referee accepts as a cylinder of
/// axis y (a faceted hexahedral cylinder of 8 segments on the circle has 90 % of it).
pub const CYLINDER_TOLERANCE: f64 = 0.12;

/// `case` with `specimen.diameter` and `specimen.height` set to the extent of its specimen
/// mesh `mesh` (a mesh file): the referee models the specimen the case runs. Refused unless the
/// mesh is a cylinder of axis y: equal x and z extents and the volume of that cylinder, within
/// [`CYLINDER_TOLERANCE`].
pub fn with_mesh_extent(case: &Case, mesh: &HexMesh) -> Result<Case, FeError> {
    let not = |why: String| {
        FeError::Unsupported(format!(
            "specimen.mesh = {:?}: {why}; the axisymmetric referee models a cylinder of axis y",
            crate::limits::shorten(&case.specimen.mesh)
        ))
    };
    let (lo, hi) = mesh.bounding_box().ok_or_else(|| not("the mesh has no nodes".into()))?;
    let extent = hi - lo;
    let diameter = 0.5 * (extent.x + extent.z);
    let number = crate::limits::number;
    if (extent.x - extent.z).abs() > CYLINDER_TOLERANCE * diameter {
        return Err(not(format!(
            "it spans {} m along x and {} m along z",
            number(extent.x),
            number(extent.z)
        )));
    }
    let cylinder = std::f64::consts::PI * diameter * diameter / 4.0 * extent.y;
    let volume = mesh.volume();
    if (volume / cylinder - 1.0).abs() > CYLINDER_TOLERANCE {
        return Err(not(format!(
            "its volume {} m³ is {} of the cylinder of its extent ({} m across, {} m high)",
            crate::limits::approx(volume),
            crate::limits::approx(volume / cylinder),
            number(diameter),
            number(extent.y)
        )));
    }
    let mut real = case.clone();
    real.specimen.diameter = diameter;
    real.specimen.height = extent.y;
    Ok(real)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::FeModel;

    #[test]
    fn a_bar_loaded_case_and_a_tiny_mesh_are_refused_with_the_value() {
        let mut case = Case::default();
        let few = FeOptions { radial_elements: 1, ..FeOptions::default() };
        let e = FeModel::new(&case, &few).expect_err("one element");
        assert!(e.to_string().contains("--elements 1"), "{e}");
        case.loading.kind = LoadingKind::Bars;
        let e = FeModel::new(&case, &FeOptions::default()).expect_err("bars");
        assert!(e.to_string().contains("loading.kind"), "{e}");
    }
}
