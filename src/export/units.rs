//! The unit systems of finite-element decks, and the one place where SI values are converted
//! into them.

use super::ExportError;

/// A consistent unit system as finite-element users run them (temperature always in K).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitSystem {
    /// m, s, kg, N, Pa, J.
    Si,
    /// mm, ms, kg, kN, GPa, J.
    MmMsKg,
    /// mm, s, tonne, N, MPa, mJ.
    MmSTonne,
}

/// The names `--units` accepts, in the order of [`UnitSystem::ALL`].
pub const UNIT_NAMES: [&str; 3] = ["si", "mm-ms-kg", "mm-s-tonne"];

impl UnitSystem {
    /// Every system, in the order of [`UNIT_NAMES`].
    pub const ALL: [UnitSystem; 3] = [UnitSystem::Si, UnitSystem::MmMsKg, UnitSystem::MmSTonne];

    /// The name `--units` takes.
    pub fn name(self) -> &'static str {
        match self {
            UnitSystem::Si => UNIT_NAMES[0],
            UnitSystem::MmMsKg => UNIT_NAMES[1],
            UnitSystem::MmSTonne => UNIT_NAMES[2],
        }
    }

    /// The base and derived units, for a card's header.
    pub fn describe(self) -> &'static str {
        match self {
            UnitSystem::Si => {
                "length m, time s, mass kg, force N, stress Pa, density kg/m^3, energy J, temperature K"
            }
            UnitSystem::MmMsKg => {
                "length mm, time ms, mass kg, force kN, stress GPa, density kg/mm^3, energy J, temperature K"
            }
            UnitSystem::MmSTonne => {
                "length mm, time s, mass tonne, force N, stress MPa, density tonne/mm^3, energy mJ, temperature K"
            }
        }
    }

    /// The unit of stress, for comments.
    pub fn stress_unit(self) -> &'static str {
        match self {
            UnitSystem::Si => "Pa",
            UnitSystem::MmMsKg => "GPa",
            UnitSystem::MmSTonne => "MPa",
        }
    }

    /// The unit of a strain rate, for comments.
    pub fn rate_unit(self) -> &'static str {
        match self {
            UnitSystem::Si | UnitSystem::MmSTonne => "1/s",
            UnitSystem::MmMsKg => "1/ms",
        }
    }

    /// (length, time, mass) of the system's base units in m, s, kg.
    fn base(self) -> (f64, f64, f64) {
        match self {
            UnitSystem::Si => (1.0, 1.0, 1.0),
            UnitSystem::MmMsKg => (1e-3, 1e-3, 1.0),
            UnitSystem::MmSTonne => (1e-3, 1.0, 1e3),
        }
    }

    /// A stress (or modulus) in Pa in this system's stress unit (mass / (length time²)).
    pub fn stress(self, pa: f64) -> f64 {
        let (l, t, m) = self.base();
        pa / (m / (l * t * t))
    }

    /// A density in kg/m³ in this system (mass / length³).
    pub fn density(self, kg_m3: f64) -> f64 {
        let (l, _, m) = self.base();
        kg_m3 / (m / (l * l * l))
    }

    /// A strain rate in 1/s in this system (1 / time).
    pub fn rate(self, per_s: f64) -> f64 {
        let (_, t, _) = self.base();
        per_s * t
    }

    /// A specific heat in J/(kg K) in this system (length² / (time² K)).
    pub fn specific_heat(self, j_kg_k: f64) -> f64 {
        let (l, t, _) = self.base();
        j_kg_k / (l * l / (t * t))
    }
}

impl std::str::FromStr for UnitSystem {
    type Err = ExportError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        UnitSystem::ALL.into_iter().find(|u| u.name() == s).ok_or_else(|| ExportError::Option {
            flag: "--units",
            value: s.to_string(),
            allowed: format!("one of {}", UNIT_NAMES.join(", ")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steel_reads_as_handbooks_give_it_in_each_system() {
        // 7850 kg/m³ = 7.85e-6 kg/mm³ = 7.85e-9 t/mm³; 184 GPa = 184e3 MPa; 460 J/(kg K) =
        // 460 kN mm/(kg K) = 4.6e8 N mm/(t K); 1000 1/s = 1 1/ms.
        let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
        assert!(close(UnitSystem::MmMsKg.density(7850.0), 7.85e-6));
        assert!(close(UnitSystem::MmSTonne.density(7850.0), 7.85e-9));
        assert!(close(UnitSystem::MmMsKg.stress(184e9), 184.0));
        assert!(close(UnitSystem::MmSTonne.stress(184e9), 184e3));
        assert!(close(UnitSystem::MmMsKg.specific_heat(460.0), 460.0));
        assert!(close(UnitSystem::MmSTonne.specific_heat(460.0), 4.6e8));
        assert!(close(UnitSystem::MmMsKg.rate(1000.0), 1.0));
        assert!(close(UnitSystem::Si.stress(1.5), 1.5));
        assert!("inch".parse::<UnitSystem>().is_err());
        assert_eq!("mm-s-tonne".parse::<UnitSystem>().ok(), Some(UnitSystem::MmSTonne));
    }
}
