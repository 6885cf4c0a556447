//! The four boundary conditions of chapter 6 (physics.md section 6) on a
//! box bed, as wall thermal conditions and the final wall loads. Walls are
//! indexed low then high per axis; the vertical axis is the last one.
//! Cold walls are held at T_ref, walls not named hot or cold are insulated.
//! The dissertation (section 6.6.3) names only the hot walls; where the
//! other walls' condition decides whether heat flows at all (BC 3: with
//! the sides insulated, a bed between two walls at one temperature is
//! isothermal) they are held at T_ref.

use crate::system::{WallLoad, WallThermal};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum BoundaryCondition {
    /// 1: the top wall moves down by eps H and is hot; the bottom wall is at T_ref; the sides are insulated.
    TopHot,
    /// 2: the top wall moves; the side walls are hot; top and bottom at T_ref.
    SidesHot,
    /// 3: the top wall moves; top and bottom walls hot; the sides at T_ref.
    TopBottomHot,
    /// 4: the top and the right walls move (eps / 2 along each axis: the
    /// dissertation's eps_x = eps_y = 0.04 at eps = 8%) and are hot; left and bottom at T_ref.
    TopRightMoveHot,
}

impl BoundaryCondition {
    pub fn number(self) -> usize {
        match self {
            BoundaryCondition::TopHot => 1,
            BoundaryCondition::SidesHot => 2,
            BoundaryCondition::TopBottomHot => 3,
            BoundaryCondition::TopRightMoveHot => 4,
        }
    }

    /// Thermal condition of each of the 2 D walls.
    pub fn thermal(self, d: usize, h_w: f64) -> Vec<WallThermal> {
        let held = WallThermal::Temperature { h_w };
        let mut t = vec![WallThermal::Insulated; 2 * d];
        let (bottom, top) = (2 * (d - 1), 2 * (d - 1) + 1);
        match self {
            BoundaryCondition::TopHot => {
                t[bottom] = held;
                t[top] = held;
            }
            BoundaryCondition::SidesHot | BoundaryCondition::TopBottomHot | BoundaryCondition::TopRightMoveHot => {
                for w in t.iter_mut() {
                    *w = held;
                }
            }
        }
        t
    }

    /// Final loads: compaction `eps` of the box extent `size` and hot walls at `t_hot`.
    pub fn loads(self, size: &[f64], eps: f64, t_ref: f64, t_hot: f64) -> Vec<WallLoad> {
        let d = size.len();
        let v = d - 1;
        let mut l = vec![
            WallLoad {
                displacement_m: 0.0,
                temperature_k: t_ref
            };
            2 * d
        ];
        let (bottom, top) = (2 * v, 2 * v + 1);
        match self {
            BoundaryCondition::TopHot => {
                l[top] = WallLoad {
                    displacement_m: eps * size[v],
                    temperature_k: t_hot,
                };
            }
            BoundaryCondition::SidesHot => {
                l[top].displacement_m = eps * size[v];
                for c in 0..v {
                    l[2 * c].temperature_k = t_hot;
                    l[2 * c + 1].temperature_k = t_hot;
                }
            }
            BoundaryCondition::TopBottomHot => {
                l[top] = WallLoad {
                    displacement_m: eps * size[v],
                    temperature_k: t_hot,
                };
                l[bottom].temperature_k = t_hot;
            }
            BoundaryCondition::TopRightMoveHot => {
                l[top] = WallLoad {
                    displacement_m: 0.5 * eps * size[v],
                    temperature_k: t_hot,
                };
                l[1] = WallLoad {
                    displacement_m: 0.5 * eps * size[0],
                    temperature_k: t_hot,
                };
            }
        }
        l
    }
}
