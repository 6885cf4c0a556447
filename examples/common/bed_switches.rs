//! The environment switches the scratch examples share, for paired runs
//! with and without a solver choice of `Bed`:
//! - `HP_SWEEP_FIRE=x`: a heat sweep is relaxed FIRE first when it moves the
//!   radii by more than x of the largest overlap (`Bed::sweep_fire_change`;
//!   `inf`: never);
//! - `HP_NO_VERGE=1`: an increment after one whose projection stalled
//!   projects again (`Bed::verge_skips_projection` off);
//! - `HP_NO_ROUGH=1`: a heated bed's jamming increment is relaxed in full
//!   before its first heat sweep (`Bed::rough_first_relaxation` off).

use hotpress::bed::Bed;

pub fn apply<const D: usize>(bed: &mut Bed<D>) {
    if let Ok(x) = std::env::var("HP_SWEEP_FIRE") {
        bed.sweep_fire_change = x.parse().expect("HP_SWEEP_FIRE: a fraction, or inf");
    }
    if std::env::var_os("HP_NO_VERGE").is_some() {
        bed.verge_skips_projection = false;
    }
    if std::env::var_os("HP_NO_ROUGH").is_some() {
        bed.rough_first_relaxation = None;
    }
}
