//! Ballistic deposition with rolling (Visscher & Bolsterli 1972; the
//! packings of Gioia et al. 2002 that chapter 6 uses): particles are dropped
//! one at a time at a random horizontal position into a box open at the
//! top, fall along -e_{D-1} until they touch the floor or a particle, then
//! roll down over their supports until they rest on the floor, on a wall
//! and a particle, or on enough particles to be stable under gravity.
//!
//! 2D is exact (event by event: the fall, then a roll about one support
//! until the next contact, both solved in closed form), so every particle
//! touches its supports to round-off. 3D settles each sphere by projected
//! descent (a step of length h down, tangent to the supports it rolls on,
//! then the sphere put back onto those supports exactly where it rolls on
//! two of them (a wall and a sphere, or two spheres) and overlaps projected
//! out, with the step halved when it stalls, down to 1e-13 R), which rests
//! the sphere in its pocket touching its supports within 1e-9 of the
//! contact distance (every sphere of cubes of 500 and 2000, 9999 of 1e4).

use super::rng::Pcg32;
use super::{assign_materials, Packing, SizeDistribution};
use crate::error::{Error, Result};
use crate::system::Vector;
use serde::{Deserialize, Serialize};

/// What to deposit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositionSpec {
    pub count: usize,
    /// Box width along the horizontal axes (m): [x] in 2D, [x, y] in 3D.
    pub width_m: Vec<f64>,
    pub sizes: SizeDistribution,
    /// Fractions of the scene's materials (one per material; empty: all the first).
    #[serde(default)]
    pub material_fractions: Vec<f64>,
    pub seed: u64,
}

/// Most particles one deposition may place.
const MAX_COUNT: usize = 10_000_000;

impl DepositionSpec {
    pub fn validate(&self, d: usize) -> Result<()> {
        if self.count == 0 || self.count > MAX_COUNT {
            return Err(Error::invalid("count", self.count, "1 to 1e7"));
        }
        if self.width_m.len() != d - 1 {
            return Err(Error::invalid(
                "width_m",
                format!("{:?}", self.width_m),
                &format!("{} horizontal widths in {d}D", d - 1),
            ));
        }
        self.sizes.validate()?;
        for &w in &self.width_m {
            if !(w.is_finite() && w >= 2.0 * self.sizes.max_radius()) {
                return Err(Error::invalid("width_m", w, "finite, at least one particle diameter"));
            }
        }
        // the deposition bins the floor by one diameter: a floor of more bins than
        // the most particles allowed only wastes memory (or overflows the allocation)
        let bins: f64 = self.width_m.iter().map(|w| w / (2.0 * self.sizes.max_radius())).product();
        if bins > MAX_COUNT as f64 {
            return Err(Error::invalid(
                "width_m",
                format!("{:?} ({bins:.3e} particle diameters of floor)", self.width_m),
                "at most 1e7 particle diameters of floor",
            ));
        }
        Ok(())
    }
}

/// Deposits the particles; the box height is the top of the highest particle
/// (where a top wall touches the bed).
pub fn deposit<const D: usize>(spec: &DepositionSpec) -> Result<Packing<D>> {
    if !(D == 2 || D == 3) {
        return Err(Error::invalid("dimension", D, "2 or 3"));
    }
    spec.validate(D)?;
    let mut rng = Pcg32::new(spec.seed);
    let radii = spec.sizes.draw(spec.count, &mut rng);
    let materials = assign_materials(spec.count, &spec.material_fractions, &mut rng);
    let positions = if D == 2 {
        deposit_2d(&radii, spec.width_m[0], &mut rng)
            .into_iter()
            .map(|(x, y)| Vector::<D>::from_fn(|c, _| if c == 0 { x } else { y }))
            .collect()
    } else {
        deposit_3d(&radii, [spec.width_m[0], spec.width_m[1]], &mut rng)
            .into_iter()
            .map(|p| Vector::<D>::from_fn(|c, _| p[c]))
            .collect::<Vec<_>>()
    };
    let mut box_size = Vector::<D>::zeros();
    for c in 0..D - 1 {
        box_size[c] = spec.width_m[c];
    }
    box_size[D - 1] = positions
        .iter()
        .zip(&radii)
        .map(|(x, r): (&Vector<D>, &f64)| x[D - 1] + r)
        .fold(0.0, f64::max);
    let p = Packing {
        positions,
        radii,
        materials,
        box_size,
    };
    p.validate()?;
    Ok(p)
}

/// Columns of placed particles binned along x, for the 2D searches.
struct Bins {
    width: f64,
    bins: Vec<Vec<usize>>,
}

impl Bins {
    fn new(box_w: f64, bin_w: f64) -> Self {
        let nb = ((box_w / bin_w).ceil() as usize).max(1);
        Bins {
            width: bin_w,
            bins: vec![Vec::new(); nb],
        }
    }
    fn insert(&mut self, i: usize, x: f64) {
        let b = ((x / self.width) as usize).min(self.bins.len() - 1);
        self.bins[b].push(i);
    }
    fn near(&self, lo: f64, hi: f64) -> impl Iterator<Item = usize> + '_ {
        let b0 = ((lo.max(0.0) / self.width) as usize).min(self.bins.len() - 1);
        let b1 = ((hi.max(0.0) / self.width) as usize).min(self.bins.len() - 1);
        (b0..=b1).flat_map(move |b| self.bins[b].iter().copied())
    }
}

fn deposit_2d(radii: &[f64], w: f64, rng: &mut Pcg32) -> Vec<(f64, f64)> {
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let mut bins = Bins::new(w, 2.0 * r_max);
    let mut placed: Vec<(f64, f64)> = Vec::with_capacity(radii.len());
    for (i, &r) in radii.iter().enumerate() {
        let x0 = r + (w - 2.0 * r) * rng.uniform();
        let (x, y) = settle_2d(x0, r, w, &placed, radii, &bins, rng, r_max);
        placed.push((x, y));
        bins.insert(i, x);
    }
    placed
}

#[allow(clippy::too_many_arguments)]
fn settle_2d(x0: f64, r: f64, w: f64, placed: &[(f64, f64)], radii: &[f64], bins: &Bins, rng: &mut Pcg32, r_max: f64) -> (f64, f64) {
    let reach = r + r_max;
    let (mut x, mut y) = (x0, f64::INFINITY);
    // Some(j): rolling about support j
    let mut support: Option<usize> = None;
    for _event in 0..10_000 {
        match support {
            None => {
                // fall: the highest contact below
                let (mut best_y, mut best) = (r, None);
                for j in bins.near(x - reach, x + reach) {
                    let (xj, yj) = placed[j];
                    let d = r + radii[j];
                    let dx = x - xj;
                    if dx.abs() >= d {
                        continue;
                    }
                    let yc = yj + (d * d - dx * dx).sqrt();
                    if yc <= y * (1.0 + 1e-14) + 1e-300 && yc > best_y {
                        best_y = yc;
                        best = Some(j);
                    }
                }
                y = best_y;
                match best {
                    None => return (x, y),
                    Some(j) => support = Some(j),
                }
            }
            Some(j) => {
                let (xj, yj) = placed[j];
                let d = r + radii[j];
                let dx = x - xj;
                let s = if dx > 0.0 {
                    1.0
                } else if dx < 0.0 {
                    -1.0
                } else if rng.uniform() < 0.5 {
                    1.0
                } else {
                    -1.0
                };
                let phi0 = (s * dx).atan2(y - yj);
                let half = std::f64::consts::FRAC_PI_2;
                let mut best = (half, Event::Free);
                // an event at phi0 itself counts when the roll moves into it
                // (a fall can end exactly in a cradle of two particles)
                let mut take = |phi: f64, e: Event| {
                    if phi > phi0 - 1e-9 && phi < best.0 {
                        best = (phi.max(phi0), e);
                    }
                };
                // floor
                let c = (r - yj) / d;
                if (-1.0..=1.0).contains(&c) && c.acos() > phi0 + 1e-13 {
                    take(c.acos(), Event::Rest);
                }
                // the wall ahead
                let sw = if s > 0.0 { (w - r - xj) / d } else { (xj - r) / d };
                if (0.0..=1.0).contains(&sw) && sw.asin() > phi0 - 1e-12 {
                    take(sw.asin(), Event::Rest);
                }
                for k in bins.near(xj - d - reach, xj + d + reach) {
                    if k == j {
                        continue;
                    }
                    let (xk, yk) = placed[k];
                    let dk = r + radii[k];
                    for p in circle_intersections((xj, yj), d, (xk, yk), dk) {
                        if s * (p.0 - xj) < -1e-15 * d {
                            continue;
                        }
                        let phi = (s * (p.0 - xj)).atan2(p.1 - yj);
                        // direction of motion at phi, and whether it heads into k
                        let (tx, ty) = (s * phi.cos(), -phi.sin());
                        if (xk - p.0) * tx + (yk - p.1) * ty <= 0.0 {
                            continue;
                        }
                        take((s * (p.0 - xj)).atan2(p.1 - yj), Event::Touch(k));
                    }
                }
                let (phi, ev) = best;
                x = xj + s * d * phi.sin();
                y = yj + d * phi.cos();
                match ev {
                    Event::Free => {
                        // level with the support: leaves it and falls
                        if phi >= half {
                            x = xj + s * d;
                            y = yj;
                        }
                        support = None;
                    }
                    Event::Rest => return (x, y.max(r)),
                    Event::Touch(k) => {
                        let xk = placed[k].0;
                        if (xj - x) * (xk - x) <= 0.0 {
                            return (x, y); // cradled between j and k
                        }
                        // both supports on one side: roll on over the nearer one
                        support = Some(if (xk - x).abs() < (xj - x).abs() { k } else { j });
                        if support == Some(j) {
                            // cannot progress about j: rest (degenerate, measure zero)
                            return (x, y);
                        }
                    }
                }
            }
        }
    }
    (x, y)
}

#[derive(Clone, Copy)]
enum Event {
    Free,
    Rest,
    Touch(usize),
}

fn circle_intersections(a: (f64, f64), ra: f64, b: (f64, f64), rb: f64) -> Vec<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let d2 = dx * dx + dy * dy;
    let d = d2.sqrt();
    if d == 0.0 || d > ra + rb || d < (ra - rb).abs() {
        return Vec::new();
    }
    let l = (ra * ra - rb * rb + d2) / (2.0 * d);
    let h = (ra * ra - l * l).max(0.0).sqrt();
    let (ux, uy) = (dx / d, dy / d);
    let (mx, my) = (a.0 + l * ux, a.1 + l * uy);
    vec![(mx - h * uy, my + h * ux), (mx + h * uy, my - h * ux)]
}

fn deposit_3d(radii: &[f64], w: [f64; 2], rng: &mut Pcg32) -> Vec<[f64; 3]> {
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let bw = 2.0 * r_max;
    let (nx, ny) = (((w[0] / bw).ceil() as usize).max(1), ((w[1] / bw).ceil() as usize).max(1));
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); nx * ny];
    let bin = |x: f64, y: f64| (((x / bw) as usize).min(nx - 1), ((y / bw) as usize).min(ny - 1));
    let mut placed: Vec<[f64; 3]> = Vec::with_capacity(radii.len());
    let mut near: Vec<usize> = Vec::new();
    let (mut supports, mut sliding): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    let mut walls: Vec<(usize, f64, f64)> = Vec::new();
    for (i, &r) in radii.iter().enumerate() {
        let mut p = [r + (w[0] - 2.0 * r) * rng.uniform(), r + (w[1] - 2.0 * r) * rng.uniform(), 0.0];
        // start just above the highest particle of the column
        near.clear();
        let (bx, by) = bin(p[0], p[1]);
        for ix in bx.saturating_sub(1)..=(bx + 1).min(nx - 1) {
            for iy in by.saturating_sub(1)..=(by + 1).min(ny - 1) {
                near.extend_from_slice(&cols[ix * ny + iy]);
            }
        }
        p[2] = near.iter().map(|&j| placed[j][2] + radii[j] + r).fold(r, f64::max) + r;
        let mut h = 0.5 * r;
        for _it in 0..20_000 {
            let before = p;
            // the spheres that p can touch in this iteration: within
            // r + r_j + reach of where it starts, reach the most an accepted
            // iteration moves it (checked below). Bins (2 r_max wide) are
            // taken to cover the whole horizontal reach and only spheres
            // within it vertically are kept: the 3 x 3 columns around p's bin
            // without the vertical filter took 129 s CPU for 2000 spheres
            // (15x the load path), and with a fixed 3 x 3 and a fixed band a
            // sphere projected across its bin's edge met spheres outside the
            // list (an overlap of 0.09 R in a deposit of 1e4).
            let reach = 2.0 * h;
            let range = r + r_max + reach;
            near.clear();
            let lo = bin(p[0] - range, p[1] - range);
            let hi = bin(p[0] + range, p[1] + range);
            for ix in lo.0..=hi.0 {
                for iy in lo.1..=hi.1 {
                    near.extend(cols[ix * ny + iy].iter().copied().filter(|&j| (placed[j][2] - p[2]).abs() < range));
                }
            }
            // touching constraints: outward normals of supports and walls
            let mut normals: Vec<[f64; 3]> = Vec::new();
            supports.clear();
            for &j in &near {
                let (d, len) = offset(&p, &placed[j]);
                if len < (r + radii[j]) * (1.0 + 1e-9) {
                    normals.push([d[0] / len, d[1] / len, d[2] / len]);
                    supports.push(j);
                }
            }
            // the side walls it touches: (axis, plane of its centre, outward normal)
            walls.clear();
            for (c, lo, hi) in [(0, r, w[0] - r), (1, r, w[1] - r)] {
                if p[c] <= lo * (1.0 + 1e-12) {
                    walls.push((c, lo, 1.0));
                }
                if p[c] >= hi * (1.0 - 1e-12) {
                    walls.push((c, hi, -1.0));
                }
            }
            for &(c, _, sign) in &walls {
                let mut n = [0.0; 3];
                n[c] = sign;
                normals.push(n);
            }
            if p[2] <= r * (1.0 + 1e-12) {
                break; // on the floor
            }
            let dir = descent_direction(&normals);
            let speed = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
            if speed < 1e-9 {
                break; // stable on its supports
            }
            // the supports the sphere rolls on (the step is tangent to
            // them): a straight step leaves each a gap of ~h^2 / 2R, beyond
            // the 1e-9 that finds them again, and without pulling the
            // sphere back onto them it fell off, hit the next sphere, and
            // chattered in its pocket until the iteration cap (a fifth of
            // the spheres of a cube, 7 ms each)
            sliding.clear();
            sliding.extend(
                supports
                    .iter()
                    .zip(&normals)
                    .filter(|(_, n)| (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]).abs() < 1e-9 * speed)
                    .map(|(&j, _)| j),
            );
            // A wall it slides along holds it: its projections onto spheres
            // stay in the wall's plane. Projected along the centre line and
            // clamped back, a sphere squeezed between a wall and a support
            // (normals ~170 degrees apart) converged by ~2% a sweep, the
            // sweeps hit their cap, the step was rejected, and the sphere
            // crept along the wall until the iteration cap (8 of a 2000
            // cube; docs/beds.md).
            let mut held = walls.iter().filter(|&&(c, _, _)| dir[c].abs() < 1e-9 * speed);
            let plane = match (held.next(), held.next()) {
                (Some(&(c, v, _)), None) => Some((c, v)),
                _ => None,
            };
            let project = |p: &[f64; 3], q: &[f64; 3], d: &[f64; 3], len: f64, want: f64| match plane {
                Some((c, v)) => at_distance_in_plane(p, q, want, c, v).unwrap_or_else(|| at_distance(q, d, len, want)),
                None => at_distance(q, d, len, want),
            };
            // a step of length h along the descent (|dir| is the slope's
            // sine: unscaled, a sphere in a nearly level groove crept by h
            // sin and descended by h sin^2, below the 1e-3 h sin the test
            // for an undone step asks, and stopped, still rolling)
            for c in 0..3 {
                p[c] += h * dir[c] / speed;
            }
            let mut clean = false;
            for _sweep in 0..100 {
                let mut moved = false;
                // two spheres it rolls between: onto the circle where both
                // touch it at once (the same slow alternation as against a
                // wall where they sit on opposite sides of it)
                let off = |p: &[f64; 3], j: usize| (offset(p, &placed[j]).1 - (r + radii[j])).abs() > 1e-13 * (r + radii[j]);
                if let ([a, b], None) = (sliding.as_slice(), plane) {
                    if off(&p, *a) || off(&p, *b) {
                        if let Some(x) = on_two_spheres(&p, &placed[*a], r + radii[*a], &placed[*b], r + radii[*b]) {
                            p = x;
                            moved = true;
                        }
                    }
                }
                for &j in &sliding {
                    let (q, want) = (placed[j], r + radii[j]);
                    let (d, len) = offset(&p, &q);
                    if len > want * (1.0 + 1e-13) {
                        p = project(&p, &q, &d, len, want);
                        moved = true;
                    }
                }
                for &j in &near {
                    let (q, want) = (placed[j], r + radii[j]);
                    let (d, len) = offset(&p, &q);
                    // an overlap of round-off is left: a projection lands
                    // within an ulp of touching, on either side, and with
                    // two or more supports the sweeps re-projected such
                    // overlaps until their cap of 100, the step was
                    // rejected and halved (the deposition of 600 spheres
                    // spent ~90% of its time so)
                    if len < want * (1.0 - 1e-13) && len > 0.0 {
                        p = project(&p, &q, &d, len, want);
                        moved = true;
                    }
                }
                let clamped = [p[0].clamp(r, w[0] - r), p[1].clamp(r, w[1] - r), p[2].max(r)];
                if clamped != p {
                    p = clamped;
                    moved = true;
                }
                if !moved {
                    clean = true;
                    break;
                }
            }
            let moved = ((p[0] - before[0]).powi(2) + (p[1] - before[1]).powi(2) + (p[2] - before[2]).powi(2)).sqrt();
            if !clean || moved > reach {
                // projections fight (sphere wedged against a wall), or carried
                // p beyond the spheres it was checked against: reject the step
                p = before;
                h *= 0.5;
                if h < 1e-13 * r {
                    break;
                }
                continue;
            }
            if before[2] - p[2] < 1e-3 * h * speed {
                // the projection undid the step (a new contact ahead): shorter steps
                h *= 0.5;
                if h < 1e-13 * r {
                    break;
                }
            } else {
                h = (h * 1.5).min(0.5 * r);
            }
        }
        placed.push(p);
        let (bx, by) = bin(p[0], p[1]);
        cols[bx * ny + by].push(i);
    }
    placed
}

/// p - q and its length.
fn offset(p: &[f64; 3], q: &[f64; 3]) -> ([f64; 3], f64) {
    let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    (d, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
}

/// The point along q + d at distance `want` from q (|d| = len).
fn at_distance(q: &[f64; 3], d: &[f64; 3], len: f64, want: f64) -> [f64; 3] {
    let f = want / len;
    [q[0] + d[0] * f, q[1] + d[1] * f, q[2] + d[2] * f]
}

/// The point at distance `want` from q nearest to p within the plane x_c =
/// v (a sphere held on a wall): q's foot in the plane plus the in-plane
/// offset of p, scaled to the circle's radius. None where the plane misses
/// the sphere of radius `want` or p is over q's foot.
fn at_distance_in_plane(p: &[f64; 3], q: &[f64; 3], want: f64, c: usize, v: f64) -> Option<[f64; 3]> {
    let rho2 = want * want - (q[c] - v) * (q[c] - v);
    let mut foot = *q;
    foot[c] = v;
    let (mut d, _) = offset(p, &foot);
    d[c] = 0.0;
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if rho2 <= 0.0 || len == 0.0 {
        return None;
    }
    let mut out = at_distance(&foot, &d, len, rho2.sqrt());
    out[c] = v;
    Some(out)
}

/// The point nearest to p at distance a from qa and b from qb: on the
/// circle where the two spheres meet, of centre qa + t e (e the unit axis
/// qa -> qb, t = (a^2 - b^2 + D^2) / 2D) and radius sqrt(a^2 - t^2), in
/// the direction of p's offset from the axis. None where the spheres do
/// not meet or p is on the axis.
fn on_two_spheres(p: &[f64; 3], qa: &[f64; 3], a: f64, qb: &[f64; 3], b: f64) -> Option<[f64; 3]> {
    let (axis, dist) = offset(qb, qa);
    if dist == 0.0 {
        return None;
    }
    let e = [axis[0] / dist, axis[1] / dist, axis[2] / dist];
    let t = (a * a - b * b + dist * dist) / (2.0 * dist);
    let rho2 = a * a - t * t;
    let c = [qa[0] + t * e[0], qa[1] + t * e[1], qa[2] + t * e[2]];
    let (mut d, _) = offset(p, &c);
    let along = d[0] * e[0] + d[1] * e[1] + d[2] * e[2];
    for k in 0..3 {
        d[k] -= along * e[k];
    }
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if rho2 <= 0.0 || len == 0.0 {
        return None;
    }
    Some(at_distance(&c, &d, len, rho2.sqrt()))
}

/// The steepest descent under gravity (-z) that does not move into any of
/// the touching constraints (outward normals n_i: d . n_i >= 0): the
/// projection of -e_z onto the face of the constraint cone found by trying
/// every active set of up to three constraints.
fn descent_direction(normals: &[[f64; 3]]) -> [f64; 3] {
    let g = [0.0, 0.0, -1.0];
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let feasible = |d: &[f64; 3]| normals.iter().all(|n| dot(d, n) >= -1e-12);
    if feasible(&g) {
        return g;
    }
    let mut best = [0.0; 3];
    let mut best_v = 0.0;
    let m = normals.len();
    let mut consider = |d: [f64; 3]| {
        let v = -d[2];
        if v > best_v + 1e-15 && feasible(&d) {
            best_v = v;
            best = d;
        }
    };
    for i in 0..m {
        let n = normals[i];
        let k = dot(&g, &n);
        consider([g[0] - k * n[0], g[1] - k * n[1], g[2] - k * n[2]]);
        for o in &normals[i + 1..m] {
            // along the line orthogonal to both normals
            let l = [n[1] * o[2] - n[2] * o[1], n[2] * o[0] - n[0] * o[2], n[0] * o[1] - n[1] * o[0]];
            let ll = dot(&l, &l);
            if ll < 1e-20 {
                continue;
            }
            let k = dot(&g, &l) / ll;
            consider([k * l[0], k * l[1], k * l[2]]);
        }
    }
    // three or more independent constraints leave no direction: stable (best stays 0)
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(n: usize, w: Vec<f64>, seed: u64) -> DepositionSpec {
        DepositionSpec {
            count: n,
            width_m: w,
            sizes: SizeDistribution::Monodisperse { radius_m: 4e-3 },
            material_fractions: vec![],
            seed,
        }
    }

    #[test]
    fn deposits_in_2d_touching_and_seeded() {
        let a = deposit::<2>(&spec(400, vec![0.2], 5)).unwrap();
        let b = deposit::<2>(&spec(400, vec![0.2], 5)).unwrap();
        let c = deposit::<2>(&spec(400, vec![0.2], 6)).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let phi = a.packing_fraction();
        // rolling deposition of discs: ~0.8 in the bulk, less near the walls and the rough top
        assert!(phi > 0.6 && phi < 0.9, "{phi}");
        // every particle rests on something: at least one touching neighbour or the floor
        let pairs = crate::neighbors::candidate_pairs(&a.positions, &a.radii, 1e-9 * 4e-3);
        let mut deg = vec![0; a.len()];
        for (m, n) in pairs {
            deg[m] += 1;
            deg[n] += 1;
        }
        for (i, &d) in deg.iter().enumerate() {
            assert!(d > 0 || a.positions[i][1] - 4e-3 < 1e-12, "particle {i} floats");
        }
    }

    #[test]
    fn deposits_a_3d_cube_without_overlap() {
        // the chapter 6 cube's shape at 500 spheres: before the neighbour
        // list covered the whole move of an iteration, this deposit put
        // spheres 106 and 154 0.019 R into each other (deposit() validates:
        // an overlap beyond 1e-9 R is an error)
        let n = 500;
        let w = (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * 4e-3f64.powi(3) / 0.58).cbrt();
        let p = deposit::<3>(&spec(n, vec![w, w], 1)).unwrap();
        assert_eq!(p.len(), n);
    }

    #[test]
    fn every_3d_sphere_comes_to_rest_in_its_pocket() {
        // resting: on the floor, or no descent left under the constraints
        // of the spheres placed before it (touching within 1e-9) and the
        // walls. Before the sphere was held on the supports it rolls on,
        // 31% of a 2000 cube chattered in their pockets until the cap; with
        // it, 11 of 2000 still stopped early: 8 squeezed between a wall and
        // a sphere (alternating projections onto the two, ~2% closer a
        // sweep) crept to the cap, and 3 in nearly level grooves, stepping
        // h sin and descending h sin^2, took their steps for undone. Now all
        // 2000 rest (9999 of 1e4); at most 2 may not
        let n = 2000;
        let w = (n as f64 * 4.0 / 3.0 * std::f64::consts::PI * 4e-3f64.powi(3) / 0.58).cbrt();
        let p = deposit::<3>(&spec(n, vec![w, w], 1)).unwrap();
        let r = 4e-3;
        let mut resting = 0;
        for (i, x) in p.positions.iter().enumerate() {
            if x[2] <= r * (1.0 + 1e-12) {
                resting += 1;
                continue;
            }
            let mut normals = Vec::new();
            for y in &p.positions[..i] {
                let (d, len) = offset(&[x[0], x[1], x[2]], &[y[0], y[1], y[2]]);
                if len < 2.0 * r * (1.0 + 1e-9) {
                    normals.push([d[0] / len, d[1] / len, d[2] / len]);
                }
            }
            for c in 0..2 {
                if x[c] <= r * (1.0 + 1e-12) {
                    normals.push(if c == 0 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] });
                }
                if x[c] >= (w - r) * (1.0 - 1e-12) {
                    normals.push(if c == 0 { [-1.0, 0.0, 0.0] } else { [0.0, -1.0, 0.0] });
                }
            }
            let d = descent_direction(&normals);
            if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < 1e-9 {
                resting += 1;
            }
        }
        assert!(resting + 2 >= n, "{resting} of {n} at rest");
    }

    #[test]
    fn deposits_in_3d_without_overlap() {
        let p = deposit::<3>(&spec(300, vec![0.06, 0.06], 1)).unwrap();
        let phi = p.packing_fraction();
        assert!(phi > 0.4 && phi < 0.7, "{phi}");
    }
}
