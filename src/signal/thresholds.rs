//! The thresholds and windows of signal analysis in one list: where each lives, what it
//! means, its unit and why it has its value. Each is a constant next to the code that uses it
//! (rustdoc shows its value there); this module holds no code.
//!
//! | Parameter | Meaning | Unit | Why |
//! |---|---|---|---|
//! | [`super::onset::ONSET_FRACTION`] | a force above this fraction of the run's peak counts as contact (the moment of contact, held from the last rise of every force) | 1 | 1 %: a brief spike before the last rise is not the onset |
//! | [`super::waves::PLATEAU`] | samples above this fraction of the peak mean force are the loaded plateau | 1 | not the rise and fall of the pulse |
//! | `waves.rs` `EQUILIBRIUM_FLOOR` | below this fraction of the peak mean force the equilibrium ratio is not reported | 1 | a ratio of two small forces is noise |
//! | [`super::pulses::CORRELATION_RANGE`] | half-width of the cross-correlation search around 2 d_I / c0 | 1 (of the delay) | ±10 % around the nominal delay |
//! | `pulses.rs` `SHIFT_RESOLUTION` | the refinement of the two delays ends at a step below this | samples | far below a sample |
//! | [`super::pulses::UNIFORM_STEP`] | largest relative deviation of a record's time step from its median | 1 | 0.1 %: a step off by more is a lost or late sample |
//! | [`super::faces::MAX_STEP_RATIO`] | steps of a wave record up to this multiple of its mean are resampled, longer ones are gaps | 1 | history rows fall one or two solver steps apart |
//! | [`super::dispersion::MAX_AMPLITUDE_FACTOR`] | the dispersion correction's cutoff: where the amplitude factor M1 first reaches it | 1 | d/Λ ≈ 0.61 for ν = 0.29 |
//! | `dispersion.rs` `MAX_KA`, `SCAN_STEP` | the largest wavenumber k·a solved for, and the scan step bracketing the first root | 1, c/c0 | beyond it the first mode is at the Rayleigh speed to 1e-9; the modes are 0.04 c0 apart |
//!
//! What a user sets lives in the setup file ([`super::setup::Setup`], docs/analysis.md): the
//! pulse detection `threshold`, the windows' start and end times, the filter's order and
//! window, and the dispersion correction.
