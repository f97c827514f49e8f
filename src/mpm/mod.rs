//! The explicit CPDI1 material point solver (sections 2, 2.2 and Table 3 of the seed paper).
//!
//! One step, in the order of Table 3 (see [`Solver::step`]):
//! 1. contact: penalty forces of the rigid planes on the material points (`contact`);
//! 2. particle-to-grid: mass, momentum and force through the CPDI1 shape functions (Eq. 7);
//! 3. grid solution: `a = F/M`, `v^{t+1/2} = p/M + a Δt` (lumped mass), after the mirror
//!    planes of a symmetric model ([`Grid::set_mirror`]);
//! 4. grid-to-particle: `x += v^{t+1/2} Δt`, `v += a Δt`, `F ← (I + grad v Δt) F` (Eq. 5–6);
//! 5. stress update: `σ = σ̂(F)` (Update-Stress-Last).

pub(crate) mod contact;
pub(crate) mod cpdi;
pub(crate) mod grid;
pub(crate) mod particles;
pub(crate) mod solver;
pub(crate) mod stability;

pub use grid::NodeMotion;

pub use contact::{impedance_step, Contact, ContactPoints, ImpedanceDrive, PenaltyLaw, RigidPlane};
pub use cpdi::CpdiDomain;
pub use grid::Grid;
pub use particles::Particles;
pub use solver::{PhaseTimes, Solver, Unstable};
