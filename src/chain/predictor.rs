//! The chain's load-step predictor: the wall increments spread affinely
//! along the chain, temperatures shifted by the linear interpolation of the
//! wall temperature increments. Exact for the isothermal identical chain.

use crate::load_path::Predictor;
use crate::newton::State;
use crate::system::{ParticleSystem, Vector, WallLoad};

pub struct Affine;

impl Predictor<1> for Affine {
    fn predict(
        &self,
        sys: &ParticleSystem<1>,
        state: &State<1>,
        from: &[WallLoad],
        to: &[WallLoad],
        du: &mut [Vector<1>],
        temps: &mut [f64],
    ) {
        let l0 = -sys.walls[1].offset_ref;
        // left wall moves +x by its displacement, right wall -x.
        let dl = to[0].displacement_m - from[0].displacement_m;
        let dr = -(to[1].displacement_m - from[1].displacement_m);
        let (tl, tr) = (
            to[0].temperature_k - from[0].temperature_k,
            to[1].temperature_k - from[1].temperature_k,
        );
        let first = from[0].temperature_k == sys.laws.t_ref_k && state.temperatures_k.iter().all(|&t| t == sys.laws.t_ref_k);
        for (i, p) in sys.particles.iter().enumerate() {
            let xi = p.position_ref[0] / l0;
            du[i][0] = dl + (dr - dl) * xi;
            temps[i] = if first {
                // from the reference state: the conduction profile between the walls
                to[0].temperature_k + (to[1].temperature_k - to[0].temperature_k) * xi
            } else {
                state.temperatures_k[i] + tl + (tr - tl) * xi
            };
        }
    }
}
