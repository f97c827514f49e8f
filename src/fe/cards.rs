//! The deck's cards besides the mesh: the materials (the hardening law tabulated), the
//! penalty contact with friction, the boundary conditions and the quasi-static step.

use super::{penalty_slope, FeError, TABLE_MAX_STRAIN, TABLE_POINTS};
use crate::shpb::Case;

/// The equivalent plastic strains of the tabulated hardening curve: 0 to
/// [`TABLE_MAX_STRAIN`], quadratically spaced (fine where Eq. 10's exponential and the power
/// law bend).
fn table_strains() -> impl Iterator<Item = f64> {
    let last = (TABLE_POINTS - 1) as f64;
    (0..TABLE_POINTS).map(move |k| TABLE_MAX_STRAIN * (k as f64 / last).powi(2))
}

/// The specimen's material (E, ν, the hardening y(α) tabulated) and the platen's (never
/// strained: all its nodes are prescribed).
pub(super) fn material_lines(out: &mut String, case: &Case) -> Result<(), FeError> {
    let m = &case.material;
    out.push_str("*MATERIAL,NAME=SPECIMEN\n*ELASTIC\n");
    out.push_str(&format!("{:.9e},{}\n", m.youngs_modulus, m.poisson_ratio));
    let law = m.principal_law().map_err(|e| FeError::Unsupported(e.to_string()))?;
    if let Some(hardening) = law.hardening {
        out.push_str("*PLASTIC\n");
        for a in table_strains() {
            let y = hardening.yield_stress(a);
            out.push_str(&format!("{y:.9e},{a:.9e}\n"));
        }
    }
    out.push_str("*MATERIAL,NAME=PLATEN\n*ELASTIC\n");
    out.push_str(&format!("{:.9e},0.25\n", 100.0 * m.youngs_modulus));
    out.push_str("*SOLID SECTION,ELSET=SPECIMEN,MATERIAL=SPECIMEN\n");
    out.push_str("*SOLID SECTION,ELSET=PLATENS,MATERIAL=PLATEN\n");
    Ok(())
}

/// Penalty contact with Coulomb friction (μ of the case, stick slope a tenth of the penalty
/// slope: the elastic slip before sliding, μ p / slope, stays below 1e-4 of the diameter).
pub(super) fn contact_lines(out: &mut String, case: &Case) {
    let slope = penalty_slope(case);
    out.push_str("*SURFACE INTERACTION,NAME=PLATEN_CONTACT\n");
    out.push_str(&format!("*SURFACE BEHAVIOR,PRESSURE-OVERCLOSURE=LINEAR\n{slope:.6e}\n"));
    let mu = case.contact.friction;
    if mu > 0.0 {
        out.push_str(&format!("*FRICTION\n{mu},{:.6e}\n", slope / 10.0));
    }
    out.push_str("*CONTACT PAIR,INTERACTION=PLATEN_CONTACT,TYPE=SURFACE TO SURFACE\n");
    out.push_str("SLAVE,MASTER\n");
}

/// Symmetry and rigid-platen conditions, the quasi-static step and its printed output.
pub(super) fn step_lines(out: &mut String, half_travel: f64, increments: usize) {
    out.push_str("*BOUNDARY\nAXIS,1,1,0.\nMIDPLANE,2,2,0.\nPLATEN,1,1,0.\n");
    let dt = 1.0 / increments as f64;
    out.push_str("*STEP,NLGEOM,INC=100000\n*STATIC\n");
    out.push_str(&format!("{dt:e},1.0,1e-6,{dt:e}\n"));
    out.push_str(&format!("*BOUNDARY\nPLATEN,2,2,{:.12e}\n", -half_travel));
    out.push_str("*NODE PRINT,NSET=PLATEN,TOTALS=ONLY\nRF\n");
    out.push_str("*NODE PRINT,NSET=SURFACE\nU\n*END STEP\n");
}
