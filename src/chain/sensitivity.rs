//! How a solved chain moves with its wall loads: the implicit function
//! theorem at the equilibrium R(x, l) = 0 gives J dx/dl = -dR/dl, with J the
//! Jacobian Newton uses, assembled at the state and factorised once. The
//! rest is closed form, so a sensitivity costs one factorisation and one
//! back-substitution per load column, and each output derivative O(1):
//!
//! - dR/dl: a wall's load enters only its own contact term, through the gap
//!   (gap = ... + wall displacement - n . u_i) and the temperature difference
//!   (T_i - T_wall); see `assembly::wall_state`. So moving the wall by d
//!   along its normal is moving the particle by -d n, and a wall's
//!   temperature changes its heat by -conductance per kelvin.
//! - outputs: a wall's force and heat, a pair's force, a particle's
//!   temperature and displacement are functions of one or two particles'
//!   state and the load, with the contact terms' own derivatives
//!   (contact.rs): d(force) = n . k_uu (du_n - du_m) + dF/dT_m dT_m + dF/dT_n dT_n
//!   (n . dn = 0 for the unit normal).
//!
//! Load columns are numbered as [`ChainLoad`](super::ChainLoad)'s fields: left displacement,
//! right displacement, left temperature, right temperature.

use super::Chain;
use crate::assembly::{assemble, pair_state, wall_state};
use crate::contact::{self, WallState, WallTerms};
use crate::linear::{BlockTridiagonal, LinearSystem};
use crate::system::Vector;

/// The factorised Jacobian of a solved chain and the state's derivatives
/// along the load columns asked for so far.
#[derive(Debug, Clone)]
pub struct LoadSensitivity {
    jac: BlockTridiagonal<2>,
    /// dx/dl_j, unknowns as the assembly's ((u, T) per particle); None until asked.
    columns: [Option<Vec<f64>>; 4],
}

/// Derivatives of one contact's force and heat (N and W per unit of the load direction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDerivative {
    pub force: f64,
    pub heat: f64,
}

impl LoadSensitivity {
    /// Assembles and factorises J at `chain`'s state. None where no contact
    /// carries load (J singular: an unloaded or insulated chain).
    pub fn new(chain: &Chain) -> Option<Self> {
        let sys = chain.system();
        let st = chain.state();
        let n_unk = sys.n_unknowns();
        let mut jac = BlockTridiagonal::<2>::new();
        let mut r = vec![0.0; n_unk];
        let scales = assemble(
            sys,
            &st.geometry,
            None,
            &st.temperatures_k,
            &chain.load().walls(),
            &vec![true; n_unk],
            &mut r,
            Some(&mut jac),
        );
        if scales.max_force <= 0.0 {
            return None;
        }
        jac.factorize().ok()?;
        Some(LoadSensitivity {
            jac,
            columns: Default::default(),
        })
    }

    /// dR/dl_j in closed form: only wall j % 2's particle has nonzero rows.
    fn load_rows(chain: &Chain, j: usize) -> Vec<f64> {
        let w = j % 2;
        let (s, t) = wall_terms(chain, w);
        let mut rows = vec![0.0; chain.system().n_unknowns()];
        if t.overlap > 0.0 {
            let i = chain.system().walls[w].candidates[0];
            // residual rows: force on i += F n, heat into i -= q (assembly.rs)
            if j < 2 {
                rows[2 * i] = -(t.k_uu * s.normal)[0];
                rows[2 * i + 1] = t.dq_du.dot(&s.normal);
            } else {
                rows[2 * i + 1] = t.conductance;
            }
        }
        rows
    }

    /// dx/dl_j, solved on first use.
    fn column(&mut self, chain: &Chain, j: usize) -> Option<&[f64]> {
        if self.columns[j].is_none() {
            let mut dx: Vec<f64> = Self::load_rows(chain, j).iter().map(|v| -v).collect();
            self.jac.solve(&mut dx);
            if dx.iter().any(|v| !v.is_finite()) {
                return None;
            }
            self.columns[j] = Some(dx);
        }
        self.columns[j].as_deref()
    }

    /// The state's derivative along the load direction `dl` (per unit of
    /// it). None where a column is not finite (J numerically singular).
    pub fn along(&mut self, chain: &Chain, dl: &[f64; 4]) -> Option<Direction> {
        let n = chain.system().n_particles();
        let mut dx = vec![0.0; 2 * n];
        for (j, &s) in dl.iter().enumerate() {
            if s != 0.0 {
                for (a, b) in dx.iter_mut().zip(self.column(chain, j)?) {
                    *a += s * b;
                }
            }
        }
        Some(Direction { dx, dl: *dl })
    }
}

/// Wall w's contact (its only candidate, the end particle) at the chain's state.
fn wall_terms(chain: &Chain, w: usize) -> (WallState<1>, WallTerms<1>) {
    let st = chain.state();
    let s = wall_state(chain.system(), &st.geometry, w, 0, None, &st.temperatures_k, &chain.load().walls());
    let t = contact::wall(&s);
    (s, t)
}

/// The linearisation of a component's current solved state, made on first
/// use and dropped when the state changes (`reset`): the columns a coupler
/// asks for one at a time share one factorisation. The chain FMU and the
/// in-process zones keep one each.
#[derive(Debug, Clone, Default)]
pub struct Linearisation(Option<Option<LoadSensitivity>>);

impl Linearisation {
    /// The state changed.
    pub fn reset(&mut self) {
        self.0 = None;
    }

    /// The sensitivity of `chain`'s state (the one this was last reset
    /// for), made now if not yet; None where its Jacobian is singular.
    pub fn of(&mut self, chain: &Chain) -> Option<&mut LoadSensitivity> {
        self.0.get_or_insert_with(|| LoadSensitivity::new(chain)).as_mut()
    }
}

/// The chain's state moved along one load direction (per unit of it).
#[derive(Debug, Clone)]
pub struct Direction {
    dx: Vec<f64>,
    dl: [f64; 4],
}

impl Direction {
    pub fn displacement(&self, i: usize) -> f64 {
        self.dx[2 * i]
    }

    pub fn temperature(&self, i: usize) -> f64 {
        self.dx[2 * i + 1]
    }

    /// Wall `w`'s force and heat (particle -> wall), as `contact::wall` gives them.
    pub fn wall(&self, chain: &Chain, w: usize) -> ContactDerivative {
        let (s, t) = wall_terms(chain, w);
        if t.overlap <= 0.0 {
            return ContactDerivative { force: 0.0, heat: 0.0 };
        }
        let i = chain.system().walls[w].candidates[0];
        // the wall moved by d is the particle moved by -d n
        let du = Vector::<1>::new(self.displacement(i)) - s.normal * self.dl[w];
        let dt = self.temperature(i);
        ContactDerivative {
            force: s.normal.dot(&(t.k_uu * du)) + t.df_dt * dt,
            heat: t.dq_du.dot(&du) + t.dq_dt * dt - t.conductance * self.dl[2 + w],
        }
    }

    /// Pair k's force and heat (m -> n), as `contact::pair` gives them.
    pub fn pair(&self, chain: &Chain, k: usize) -> ContactDerivative {
        let sys = chain.system();
        let st = chain.state();
        let t = contact::pair(&pair_state(sys, &st.geometry, k, None, &st.temperatures_k));
        if t.overlap <= 0.0 {
            return ContactDerivative { force: 0.0, heat: 0.0 };
        }
        let p = &sys.pairs[k];
        let du = Vector::<1>::new(self.displacement(p.n) - self.displacement(p.m));
        let (dt_m, dt_n) = (self.temperature(p.m), self.temperature(p.n));
        ContactDerivative {
            force: t.normal.dot(&(t.k_uu * du)) + t.df_dt[0] * dt_m + t.df_dt[1] * dt_n,
            heat: t.dq_du.dot(&du) + t.dq_dt[0] * dt_m + t.dq_dt[1] * dt_n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::{ChainLoad, ChainSpec};
    use crate::load_path::PathOptions;
    use crate::material::Material;

    fn solved(load: ChainLoad) -> Chain {
        let spec = ChainSpec::new(Material::preset("ss304").unwrap(), 12, 3.175e-3);
        let mut c = Chain::new(spec).unwrap();
        c.solve(load, &PathOptions::default()).unwrap();
        c
    }

    fn base_load() -> ChainLoad {
        ChainLoad {
            left_displacement_m: 1e-5,
            right_displacement_m: 6e-4,
            t_left_k: 350.0,
            t_right_k: 520.0,
        }
    }

    /// The closed-form dR/dl against central differences of the assembled
    /// residual at the same state. The residual is a smooth function of the
    /// load (Hertz g^(3/2) away from g = 0); steps of 1e-4 of the smallest
    /// overlap and 1e-5 of the temperature leave a truncation of ~1e-8
    /// relative and round-off ~1e-16 F / 1e-9 ~ 1e-7 of the force, so 1e-6
    /// of each row's scale separates a wrong term (order 1) from noise.
    #[test]
    fn load_rows_match_differences_of_the_residual() {
        let c = solved(base_load());
        let sys = c.system();
        let st = c.state();
        let n_unk = sys.n_unknowns();
        let overlap = crate::assembly::contacts(sys, &st.geometry, &st.temperatures_k, &c.load().walls())
            .iter()
            .map(|x| x.overlap_m)
            .fold(f64::INFINITY, f64::min);
        assert!(overlap > 0.0);
        let residual_at = |l: ChainLoad| {
            let mut r = vec![0.0; n_unk];
            assemble::<1, BlockTridiagonal<2>>(
                sys,
                &st.geometry,
                None,
                &st.temperatures_k,
                &l.walls(),
                &vec![true; n_unk],
                &mut r,
                None,
            );
            r
        };
        let r0 = residual_at(c.load());
        let scale_f = r0.iter().step_by(2).fold(0.0f64, |a, b| a.max(b.abs()));
        for j in 0..4 {
            let h = if j < 2 { 1e-4 * overlap } else { 1e-5 * 500.0 };
            let moved = |s: f64| {
                let mut l = c.load();
                match j {
                    0 => l.left_displacement_m += s,
                    1 => l.right_displacement_m += s,
                    2 => l.t_left_k += s,
                    _ => l.t_right_k += s,
                }
                residual_at(l)
            };
            let (rp, rm) = (moved(h), moved(-h));
            let exact = LoadSensitivity::load_rows(&c, j);
            for (row, e) in exact.iter().enumerate() {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                let scale = e.abs().max(fd.abs()).max(1e-9 * scale_f / h);
                assert!(
                    (e - fd).abs() <= 1e-6 * scale,
                    "column {j} row {row}: closed form {e} vs differences {fd}"
                );
            }
            assert!(exact.iter().any(|v| *v != 0.0), "column {j} moves nothing");
        }
    }

    /// Along each load column and a mixed direction, the outputs' derivatives
    /// against central differences of full solves (Newton to a residual of
    /// 1e-13 of the force scale). Steps: 1e-8 m of wall motion (2e-4 of the
    /// smallest overlap, ~5e-5 m: truncation ~4e-8) and 1e-3 K (truncation
    /// ~(1e-3 / 100 K)^2); Newton's noise over them ~1e-13 x overlap / 1e-8
    /// m ~ 1e-9 and 1e-13 x 500 K / 1e-3 K ~ 5e-8 relative. Each derivative
    /// is compared at 1e-5 of the largest of its kind (over the sampled
    /// contacts or particles), far above both and far below a wrong term.
    #[test]
    fn derivatives_match_differences_of_full_solves() {
        let c = solved(base_load());
        let mut sens = LoadSensitivity::new(&c).expect("loaded chain");
        let n = c.system().n_particles();
        let opts = PathOptions {
            newton: crate::newton::NewtonOptions {
                tolerance: 1e-13,
                ..Default::default()
            },
            ..Default::default()
        };
        let wall = |m: &Chain, w: usize| {
            contact::wall(&wall_state(
                m.system(),
                &m.state().geometry,
                w,
                0,
                None,
                &m.state().temperatures_k,
                &m.load().walls(),
            ))
        };
        let pair = |m: &Chain, k: usize| contact::pair(&pair_state(m.system(), &m.state().geometry, k, None, &m.state().temperatures_k));
        for (dl, h) in [
            ([1.0, 0.0, 0.0, 0.0], 1e-8),
            ([0.0, 1.0, 0.0, 0.0], 1e-8),
            ([0.0, 0.0, 1.0, 0.0], 1e-3),
            ([0.0, 0.0, 0.0, 1.0], 1e-3),
            ([1e-5, -0.7e-5, 0.5, 0.7], 1e-3),
        ] {
            let d = sens.along(&c, &dl).unwrap();
            let at = |s: f64| {
                let mut m = c.clone();
                let l0 = c.load();
                let l = ChainLoad {
                    left_displacement_m: l0.left_displacement_m + s * dl[0],
                    right_displacement_m: l0.right_displacement_m + s * dl[1],
                    t_left_k: l0.t_left_k + s * dl[2],
                    t_right_k: l0.t_right_k + s * dl[3],
                };
                m.solve(l, &opts).unwrap();
                m
            };
            let (p, q) = (at(h), at(-h));
            let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
            // (what, closed form, differences), by kind
            let mut kinds: Vec<Vec<(String, f64, f64)>> = vec![vec![]; 4];
            for w in 0..2 {
                let e = d.wall(&c, w);
                kinds[0].push((format!("wall {w} force"), e.force, fd(wall(&p, w).force, wall(&q, w).force)));
                kinds[1].push((format!("wall {w} heat"), e.heat, fd(wall(&p, w).heat, wall(&q, w).heat)));
            }
            for k in [0, 5, n - 2] {
                let e = d.pair(&c, k);
                kinds[0].push((format!("pair {k} force"), e.force, fd(pair(&p, k).force, pair(&q, k).force)));
                kinds[1].push((format!("pair {k} heat"), e.heat, fd(pair(&p, k).heat, pair(&q, k).heat)));
            }
            for i in [0, 6, n - 1] {
                let (sp, sq) = (p.state(), q.state());
                kinds[2].push((format!("T_{i}"), d.temperature(i), fd(sp.temperatures_k[i], sq.temperatures_k[i])));
                kinds[3].push((
                    format!("u_{i}"),
                    d.displacement(i),
                    fd(sp.geometry.displacement[i][0], sq.geometry.displacement[i][0]),
                ));
            }
            for kind in &kinds {
                let scale = kind.iter().fold(0.0f64, |a, (_, e, f)| a.max(e.abs()).max(f.abs()));
                assert!(scale > 0.0, "{:?} along {dl:?}: all zero", kind[0].0);
                for (what, e, f) in kind {
                    assert!(
                        (e - f).abs() <= 1e-5 * scale,
                        "{what} along {dl:?}: closed form {e} vs full solves {f} (scale {scale})"
                    );
                }
            }
        }
    }
}
