//! Where a solved state leaves the model's validity (physics.md section 1):
//! computed and flagged, never hidden.

use crate::assembly::{ContactKind, ContactRecord};
use crate::system::ParticleSystem;
use serde::Serialize;

/// Hertz and the conductance law assume a << R; past this a/R the state is flagged.
pub const MAX_CONTACT_RATIO: f64 = 0.2;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// Short machine-readable kind: `contact-radius`, `temperature`, `expansion-domain`, `rattlers`.
    pub kind: String,
    pub message: String,
}

/// Checks contact radii against the particle radius, temperatures against
/// each material's range and the volumetric law's domain.
pub fn check<const D: usize>(sys: &ParticleSystem<D>, contacts: &[ContactRecord], temps: &[f64]) -> Vec<Warning> {
    let mut out = Vec::new();
    let mut worst: Option<(f64, &ContactRecord)> = None;
    for c in contacts {
        if c.force_n <= 0.0 {
            continue;
        }
        let r = match c.kind {
            ContactKind::Pair { m, n } => {
                let (a, b) = (sys.radius_change(m, temps[m]).0, sys.radius_change(n, temps[n]).0);
                (sys.particles[m].radius_ref + a).min(sys.particles[n].radius_ref + b)
            }
            ContactKind::Wall { particle, .. } => sys.particles[particle].radius_ref + sys.radius_change(particle, temps[particle]).0,
        };
        let ratio = c.contact_radius_m / r;
        if worst.is_none_or(|(w, _)| ratio > w) {
            worst = Some((ratio, c));
        }
    }
    if let Some((ratio, c)) = worst {
        if ratio > MAX_CONTACT_RATIO {
            let what = match c.kind {
                ContactKind::Pair { m, n } => format!("between particles {m} and {n}"),
                ContactKind::Wall { wall, particle } => format!("between particle {particle} and wall {}", sys.walls[wall].name),
            };
            out.push(Warning {
                kind: "contact-radius".into(),
                message: format!(
                    "contact radius a/R = {ratio:.3} {what} exceeds {MAX_CONTACT_RATIO}: Hertz and the conductance law assume a << R"
                ),
            });
        }
    }
    let mut hot: Option<(f64, usize)> = None;
    for (i, &t) in temps.iter().enumerate() {
        let m = sys.material_of(i);
        if t > m.max_temperature_k || t <= 0.0 {
            let excess = if t <= 0.0 { f64::INFINITY } else { t - m.max_temperature_k };
            if hot.is_none_or(|(e, _)| excess > e) {
                hot = Some((excess, i));
            }
        }
        if sys.laws.expansion == crate::laws::ExpansionLaw::Volumetric && 1.0 + 3.0 * m.expansion_per_k * (t - sys.laws.t_ref_k) <= 0.0 {
            out.push(Warning {
                kind: "expansion-domain".into(),
                message: format!("particle {i}: 1 + 3 alpha (T - T_ref) <= 0 at T = {t} K, outside the volumetric law (eq. 2.30)"),
            });
            break;
        }
    }
    if let Some((_, i)) = hot {
        let m = sys.material_of(i);
        out.push(Warning {
            kind: "temperature".into(),
            message: format!(
                "particle {i} at {:.1} K is outside the range of {} (up to {} K)",
                temps[i], m.name, m.max_temperature_k
            ),
        });
    }
    out
}
