//! Test fixture: SS304 discs of one radius in a rectangular box of four
//! insulated walls at rest, for the relaxations' unit tests (projection,
//! FIRE).

use crate::material::Material;
use crate::system::{Laws, Particle, ParticleSystem, Vector, Wall, WallLoad, WallThermal};

/// Discs of radius `r` centred at `centres` in the box [0, size[0]] x
/// [0, size[1]] (walls "0false", "0true", "1false", "1true": low and high
/// along x, then y), with the walls' loads (no motion, 293 K).
pub fn discs_in_box(centres: &[[f64; 2]], r: f64, size: [f64; 2]) -> (ParticleSystem<2>, Vec<WallLoad>) {
    let particles = centres
        .iter()
        .map(|c| Particle {
            position_ref: Vector::<2>::new(c[0], c[1]),
            radius_ref: r,
            material: 0,
        })
        .collect();
    let mut walls = Vec::new();
    for (c, &extent) in size.iter().enumerate() {
        for high in [false, true] {
            let mut normal = Vector::<2>::zeros();
            normal[c] = if high { -1.0 } else { 1.0 };
            walls.push(Wall {
                name: format!("{c}{high}"),
                normal,
                offset_ref: if high { -extent } else { 0.0 },
                thermal: WallThermal::Insulated,
                candidates: Vec::new(),
            });
        }
    }
    let loads = vec![
        WallLoad {
            displacement_m: 0.0,
            temperature_k: 293.0
        };
        4
    ];
    (
        ParticleSystem::new(vec![Material::ss304()], particles, walls, Laws::default()),
        loads,
    )
}
