//! The dissertation's statements of chapters 6 and 7 beside what we
//! measure, with a verdict each and why they differ.
//!
//! Two single-packing cases differ when their betas differ by more than
//! twice the combined uncertainty: both statistical standard errors and,
//! twice over, the packing-to-packing scatter of beta at equal stress
//! (measured over the primary pair's seeds). A heated and an athermal run
//! of one seed share their packing up to jamming (unjammed increments
//! solve no heat), so their difference is taken seed by seed, and a mean
//! difference over n packings differs from zero when it exceeds the 95%
//! two-sided Student t quantile for n - 1 degrees of freedom times its
//! standard error (4.30 for 3 packings; 2 standard errors, which these
//! rows used before, is an 82% interval there, and the 3D verdict flipped
//! sign between two deposits of the same statistics; docs/beds.md).

use super::cases::tagged;
use super::outcome::{common_stress, Outcome};
use super::tables::fit;
use super::Options;
use crate::analysis::distribution::Fit;
use std::fmt::Write as _;

fn find<'a>(all: &'a [Outcome], name: &str) -> Option<&'a Outcome> {
    all.iter().find(|o| o.name == name && o.error.is_none())
}

/// `base` and its other seeds (`base_seedK`), finished ones only.
fn seeds<'a>(all: &'a [Outcome], base: &str) -> Vec<&'a Outcome> {
    let prefix = format!("{base}_seed");
    all.iter()
        .filter(|c| c.error.is_none() && (c.name == base || c.name.starts_with(&prefix)))
        .collect()
}

/// How beta moves along the primary beds' jammed paths (athermal and 493 K,
/// every seed): its range, the largest change between neighbouring
/// states, and on how many paths it ends above where it started.
fn path_spread(all: &[Outcome]) -> String {
    let paths: Vec<Vec<f64>> = seeds(all, "primary_athermal")
        .into_iter()
        .chain(seeds(all, "primary_493K"))
        .map(|c| c.path().iter().map(|p| p.beta.value).collect::<Vec<f64>>())
        .filter(|b| b.len() >= 2)
        .collect();
    if paths.is_empty() {
        return String::new();
    }
    let all_b = paths.iter().flatten();
    let (lo, hi) = all_b.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &b| (l.min(b), h.max(b)));
    let step = paths
        .iter()
        .flat_map(|b| b.windows(2).map(|w| (w[1] - w[0]).abs()))
        .fold(0.0, f64::max);
    let up = paths.iter().filter(|b| b.last() > b.first()).count();
    format!(
        ": over the {} primary paths (athermal and 493 K) it spans {lo:.2}-{hi:.2}, moves by up to {step:.2} between neighbouring states where the network rearranges, and ends above its value at jamming on {up} of them (beta_vs_stress.png)",
        paths.len()
    )
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Sample standard deviation (None below two values).
fn spread(v: &[f64]) -> Option<f64> {
    (v.len() > 1).then(|| (v.iter().map(|x| (x - mean(v)).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt())
}

/// beta of each case at their common stress.
fn at_common(cases: &[&Outcome]) -> Option<(f64, Vec<Fit>)> {
    let p = common_stress(cases)?;
    Some((p, cases.iter().map(|c| c.beta_at(p)).collect::<Option<_>>()?))
}

#[derive(PartialEq)]
enum Sign {
    Larger,
    Smaller,
    Same,
}

fn sign(diff: f64, u: f64) -> Sign {
    sign_k(diff, u, 2.0)
}

/// `sign` with the coverage factor k (|diff| <= k u is no difference).
fn sign_k(diff: f64, u: f64, k: f64) -> Sign {
    if diff.abs() <= k * u {
        Sign::Same
    } else if diff > 0.0 {
        Sign::Larger
    } else {
        Sign::Smaller
    }
}

fn mpa(p: f64) -> String {
    format!("{:.1} MPa", p / 1e6)
}

fn list(v: &[(String, f64)], digits: usize) -> String {
    v.iter().map(|(k, x)| format!("{k} {x:.digits$}")).collect::<Vec<_>>().join(", ")
}

/// The 97.5% quantile of Student's t with `dof` degrees of freedom (the
/// coverage factor of a two-sided 95% interval from a sample standard
/// error); the normal 1.96 from 31 on.
fn t95(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101,
        2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    T.get(dof.max(1) - 1).copied().unwrap_or(1.96)
}

/// A paired difference over seeds: mean, its uncertainty (the standard
/// error over seeds, or the two fits' errors for one seed) and the
/// coverage factor of its 95% interval (Student's t over the seeds; 2 for
/// one seed, whose fit errors are not estimated from the seeds).
struct Paired {
    mean: f64,
    u: f64,
    k: f64,
}

impl Paired {
    fn sign(&self) -> Sign {
        sign_k(self.mean, self.u, self.k)
    }

    /// "mean +/- u", and the 95% half-width where it comes from few seeds.
    fn show(&self, n: usize) -> String {
        let mut out = format!("mean {:+.3} +/- {:.3}", self.mean, self.u);
        if n > 1 {
            let _ = write!(out, "; 95% for {n}: +/- {:.3}", self.k * self.u);
        }
        out
    }
}

fn paired(d: &[(f64, f64)]) -> Paired {
    let v: Vec<f64> = d.iter().map(|x| x.0).collect();
    let (u, k) = match spread(&v) {
        Some(s) => (s / (v.len() as f64).sqrt(), t95(v.len() - 1)),
        None => (d.first().map_or(0.0, |x| x.1), 2.0),
    };
    Paired { mean: mean(&v), u, k }
}

/// (heated, athermal) pairs of seeds 1..=seeds that both finished.
fn seed_pairs<'a>(all: &'a [Outcome], hot: &str, cold: &str, seeds: u64) -> Vec<(&'a Outcome, &'a Outcome)> {
    (1..=seeds.max(1))
        .filter_map(|s| Some((find(all, &tagged(hot, s))?, find(all, &tagged(cold, s))?)))
        .collect()
}

/// beta heated minus athermal of each pair with its uncertainty: at equal
/// strain (the final states) and at the pair's common stress.
type Differences = (Vec<(f64, f64)>, Vec<(f64, f64)>);

fn differences(pairs: &[(&Outcome, &Outcome)]) -> Differences {
    let diff = |h: &Fit, a: &Fit| (h.value - a.value, (h.std_error.powi(2) + a.std_error.powi(2)).sqrt());
    let strain = pairs.iter().filter_map(|(h, a)| Some(diff(&h.beta()?, &a.beta()?))).collect();
    let stress = pairs
        .iter()
        .filter_map(|(h, a)| {
            let (_, f) = at_common(&[h, a])?;
            Some(diff(&f[0], &f[1]))
        })
        .collect();
    (strain, stress)
}

/// The differences, signed, to three decimals.
fn show(d: &[(f64, f64)]) -> String {
    d.iter().map(|x| format!("{:+.3}", x.0)).collect::<Vec<_>>().join(", ")
}

pub fn write(md: &mut String, all: &[Outcome], o: &Options) {
    let g = |n: &str| find(all, n).and_then(|c| c.gamma());
    // packing scatter at equal stress, pooled over the athermal and heated seeds
    let scatter = |base: &str| -> Option<(f64, Vec<f64>, f64)> {
        let s = seeds(all, base);
        let (p, fits) = at_common(&s)?;
        let v: Vec<f64> = fits.iter().map(|f| f.value).collect();
        Some((p, v.clone(), spread(&v)?))
    };
    let (sa, sh) = (scatter("primary_athermal"), scatter("primary_493K"));
    let s_pack = match (&sa, &sh) {
        (Some(a), Some(h)) => Some(((a.2 * a.2 + h.2 * h.2) / 2.0).sqrt()),
        (Some(a), None) => Some(a.2),
        (None, Some(h)) => Some(h.2),
        _ => None,
    };
    let sp = s_pack.unwrap_or(0.0);
    let u2 = |x: &Fit, y: &Fit| (x.std_error.powi(2) + y.std_error.powi(2) + 2.0 * sp * sp).sqrt();

    let _ = writeln!(md, "\n## The dissertation's statements beside ours\n");
    let _ = writeln!(
        md,
        "beta rises steeply with the distance from jamming (beta_vs_stress.png), and the jamming strain of a packing is known to one increment, so cases are compared at the largest top-wall stress both reach (\"common stress\"), beta interpolated in ln(stress) between states; the dissertation's own comparisons at equal strain are given beside. Two single-packing cases differ when their betas differ by more than twice the combined uncertainty: the statistical standard errors and, twice, the packing-to-packing scatter at equal stress ({}). A heated and an athermal run of one seed share their packing up to jamming, so their difference is taken seed by seed.\n",
        match s_pack {
            Some(s) => format!("{s:.3}: the standard deviation over the primary pair's {} seeds, pooled", o.seeds),
            None => "not measured: one seed only, so only the statistical errors count".into(),
        }
    );
    let _ = writeln!(md, "| dissertation (section) | ours | verdict | why |");
    let _ = writeln!(md, "|---|---|---|---|");
    let mut row = |a: &str, b: String, c: &str, d: String| {
        let _ = writeln!(md, "| {a} | {b} | {c} | {d} |");
    };

    // 1. load from the start of the stroke
    let jams: Vec<f64> = seeds(all, "primary_athermal").iter().filter_map(|c| c.jam).collect();
    if !jams.is_empty() {
        row(
            "The 2077-disc deposit (phi 0.72) carries load through the 8% stroke (6.5)",
            format!("jams at {} (seeds); no load before (every overlap < 1e-6 R)", jams.iter().map(|j| format!("{:.1}%", 100.0 * j)).collect::<Vec<_>>().join(", ")),
            "differs",
            "A frictionless deposit at phi 0.73-0.78 is floppy until it reaches the jamming density (~0.84-0.87 for discs). The dissertation's Newton (tolerance 1e-2, no energy check, no rearrangement) kept the deposit's contact network, which cannot carry load without friction. So every statistic here is taken past jamming, not at 8%.".into(),
        );
    }

    // 2. beta athermal
    if let Some((p, v, _)) = &sa {
        let m = mean(v);
        let u = sp / (v.len() as f64).sqrt();
        let path = find(all, "primary_athermal").map(|c| c.path()).unwrap_or_default();
        let range = match (path.first(), path.last()) {
            (Some(a), Some(z)) => format!(
                "; seed 1 along its jammed path: {:.2} at {} to {:.2} at {}",
                a.beta.value,
                mpa(a.stress_pa),
                z.beta.value,
                mpa(z.stress_pa)
            ),
            _ => String::new(),
        };
        row(
            "beta = 1.3413 athermal; literature 1.4 +/- 0.1 (6.5.4)",
            format!("{m:.3} +/- {u:.3} at {} (seeds: {}){range}", mpa(*p), v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", ")),
            if (m - 1.4).abs() <= 0.1 {
                "agrees with the literature"
            } else if (m - 1.4).abs() <= 0.1 + 2.0 * u {
                "consistent with the literature within the packing scatter"
            } else {
                "differs"
            },
            format!(
                "A single beta depends on where along the jammed path it is read{}. The dissertation's figure was read at 8% of an unjammed deposit network, ours at the stated stress of a jammed one.",
                path_spread(all)
            ),
        );
    }

    // 3. beta falls with heating, seed by seed
    let pairs = seed_pairs(all, "primary_493K", "primary_athermal", o.seeds);
    if !pairs.is_empty() {
        let (strain, stress) = differences(&pairs);
        let ps = paired(&strain);
        let verdict = match ps.sign() {
            Sign::Smaller => "agrees",
            Sign::Larger => "differs: beta rises",
            Sign::Same => "no significant change",
        };
        let why = if stress.is_empty() {
            "The heated and athermal stress ranges do not overlap: no comparison at equal stress.".to_string()
        } else {
            let pp = paired(&stress);
            format!(
                "Heating a jammed bed between walls that do not give way adds load: the particles expand, so at the same strain the heated bed is deeper past jamming. At equal top-wall stress the differences are {} ({}): {}",
                show(&stress),
                pp.show(stress.len()),
                if pp.sign() == Sign::Same {
                    "none beyond the uncertainty, so heating acts on the force distribution as extra compression. The dissertation's statement came from an unjammed deposit network solved to 1e-2."
                } else {
                    "heating changes the force distribution beyond the extra compression (the temperature gradient makes the expansion, hence the load, non-uniform)."
                }
            )
        };
        row(
            "beta falls as the bed is heated: more forces above the mean (6.5.4, 7)",
            format!(
                "493 K minus athermal at equal strain, seed by seed: {} ({})",
                show(&strain),
                ps.show(strain.len())
            ),
            verdict,
            why,
        );
    }

    // 4. beta vs top-wall temperature (seed 1)
    let names = [
        ("primary_athermal", 293.0),
        ("primary_333K", 333.0),
        ("primary_413K", 413.0),
        ("primary_493K", 493.0),
    ];
    let cs: Vec<(&Outcome, f64)> = names.iter().filter_map(|(n, t)| Some((find(all, n)?, *t))).collect();
    if cs.len() > 2 {
        let fin: Vec<(String, f64)> = cs
            .iter()
            .filter_map(|(c, t)| Some((format!("{t:.0} K"), c.beta()?.value)))
            .collect();
        let refs: Vec<&Outcome> = cs.iter().map(|x| x.0).collect();
        let common = at_common(&refs);
        let down = fin.windows(2).all(|w| w[1].1 < w[0].1);
        let up = fin.windows(2).all(|w| w[1].1 > w[0].1);
        row(
            "beta decreases gradually with the top-wall temperature, 333-493 K (6.5.4)",
            format!(
                "at equal strain: {}; at the common stress{}",
                list(&fin, 3),
                match &common {
                    Some((p, f)) => format!(" {}: {}", mpa(*p), list(&cs.iter().zip(f).map(|((_, t), f)| (format!("{t:.0} K"), f.value)).collect::<Vec<_>>(), 3)),
                    None => ": the stress ranges do not overlap".into(),
                }
            ),
            if down {
                "agrees"
            } else if up {
                "differs: rises"
            } else {
                "not monotone"
            },
            format!("One packing (seed 1): steps between neighbouring temperatures are within the packing scatter ({sp:.3}) unless larger than twice it; see the row above for the mechanism."),
        );
    }

    // 5. heat distribution independent of the gradient
    let gs: Vec<(String, Fit)> = [("primary_333K", 333.0), ("primary_413K", 413.0), ("primary_493K", 493.0)]
        .iter()
        .filter_map(|(n, t)| Some((format!("{t:.0} K"), g(n)?)))
        .collect();
    if gs.len() > 1 {
        let (lo, hi) = gs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, f)| {
            (l.min(f.value), h.max(f.value))
        });
        let se = gs.iter().map(|(_, f)| f.std_error).fold(0.0, f64::max);
        row(
            "q/<q> follows a power law in log-log, independent of the thermal gradient (6.5.5, 7)",
            format!("exponents {} (spread {:.2}, fit s.e. <= {se:.2})", list(&gs.iter().map(|(k, f)| (k.clone(), f.value)).collect::<Vec<_>>(), 2), hi - lo),
            if hi - lo <= 4.0 * se.max(0.05) { "agrees" } else { "differs" },
            "At fixed contacts the steady heat balance is linear in the wall temperature difference, so q/<q> would not depend on it at all; what moves the exponent is the contact network, which the expansion changes (more contacts, larger radii in the hot region).".into(),
        );
    }

    // 6. heat distribution vs compaction
    if let Some(h) = find(all, "primary_493K") {
        let j = h.jam.unwrap_or(0.0);
        let path: Vec<(String, f64)> = h
            .steps
            .iter()
            .filter(|s| s.s.jammed && s.s.heat_distribution.power_law.samples > 2)
            .map(|s| (format!("{:.1}%:", 100.0 * (s.eps - j)), s.s.heat_distribution.power_law.value))
            .collect();
        if path.len() > 1 {
            row(
                "Past a certain compaction the contact network controls the heat distribution (6.5.6, figure 6.15)",
                format!("exponent along the stroke (eps - eps_J): {}", list(&path, 2)),
                "consistent",
                "No heat flows before jamming (no load, no contact radius), so in ours the network controls the heat from its first flow; the exponent then follows the network's growth (Z and the contact radii rise with compaction): heat_distribution_vs_compaction.png.".into(),
            );
        }
    }

    // 7. size ratio
    if let (Some(m), Some(b6), Some(b8)) = (
        find(all, "primary_493K"),
        find(all, "bidisperse_4_6mm"),
        find(all, "bidisperse_4_8mm"),
    ) {
        if let Some((p, f)) = at_common(&[m, b6, b8]) {
            let ok = sign(f[0].value - f[1].value, u2(&f[0], &f[1])) == Sign::Larger
                && sign(f[1].value - f[2].value, u2(&f[1], &f[2])) == Sign::Larger;
            let any = f[0].value > f[1].value && f[1].value > f[2].value;
            row(
                "Similar-size particles give more evenly distributed forces: beta mono > 4/6 mm > 4/8 mm (6.6, 7)",
                format!("at {} (493 K): mono {}, 4/6 mm {}, 4/8 mm {}", mpa(p), fit(&f[0]), fit(&f[1]), fit(&f[2])),
                if ok {
                    "agrees"
                } else if any {
                    "same order, not significant"
                } else {
                    "differs"
                },
                format!(
                    "Differences {:+.3} (mono - 4/6) and {:+.3} (4/6 - 4/8) against 2 x {:.3} and 2 x {:.3}; one packing each. Size disorder gives the large discs more contacts, and so larger forces.",
                    f[0].value - f[1].value,
                    f[1].value - f[2].value,
                    u2(&f[0], &f[1]),
                    u2(&f[1], &f[2])
                ),
            );
        }
    }

    // 8. teflon/ss304
    if let (Some(m), Some(t)) = (find(all, "primary_493K"), find(all, "teflon_ss304_50_50")) {
        let heat = format!(
            "; heat exponent {} vs {}",
            g("teflon_ss304_50_50").map_or("-".into(), |f| format!("{:.2}", f.value)),
            g("primary_493K").map_or("-".into(), |f| format!("{:.2}", f.value))
        );
        let (ours, verdict) = match at_common(&[t, m]) {
            Some((p, f)) => (
                format!("beta at {}: teflon/SS304 {} vs SS304 {}{heat}", mpa(p), fit(&f[0]), fit(&f[1])),
                match sign(f[0].value - f[1].value, u2(&f[0], &f[1])) {
                    Sign::Larger => "agrees (forces more uniform)",
                    Sign::Smaller => "differs: less uniform",
                    Sign::Same => "no significant difference",
                },
            ),
            None => (format!("stress ranges do not overlap{heat}"), "not comparable"),
        };
        row(
            "A 50/50 teflon/SS304 bed (teflon's larger expansion) has more uniform force and heat distributions, its heat distribution not characteristically different (6.6, 7)",
            ours,
            verdict,
            "Teflon is ~400 times softer than SS304 and conducts ~60 times less: the SS304 skeleton carries the load and the heat, the teflon discs sit in it with small forces, which widens P(f) towards small f; the tail above the mean is that of the SS304 network.".into(),
        );
    }

    // 9-11. boundary conditions
    let bc_names = [
        ("BC1", "bc1_top_hot"),
        ("BC2", "bc2_sides_hot"),
        ("BC3", "bc3_top_bottom_hot"),
        ("BC4", "bc4_top_right_move_hot"),
    ];
    let bcs: Vec<(&str, &Outcome)> = bc_names.iter().filter_map(|(k, n)| Some((*k, find(all, n)?))).collect();
    if bcs.len() == 4 {
        let refs: Vec<&Outcome> = bcs.iter().map(|x| x.1).collect();
        if let Some((p, f)) = at_common(&refs) {
            row(
                "A thermal gradient aligned with the applied force (BC1) gives more uniform forces than one across it (BC2) (6.6.3, 7; all four at 393 K)",
                format!("at {}: BC1 {}, BC2 {}", mpa(p), fit(&f[0]), fit(&f[1])),
                match sign(f[0].value - f[1].value, u2(&f[0], &f[1])) {
                    Sign::Larger => "agrees",
                    Sign::Smaller => "differs",
                    Sign::Same => "no significant difference",
                },
                "BC1 and BC2 compress the same packing the same way and differ in which walls are hot, i.e. where the particles expand; compared at equal stress the extra load of the expansion is taken out.".into(),
            );
            row(
                "The force distributions of BC1 and BC3 differ little: the direction of heat transfer against the force matters (6.6.3)",
                format!("at {}: BC1 {}, BC3 {}", mpa(p), fit(&f[0]), fit(&f[2])),
                match sign(f[0].value - f[2].value, u2(&f[0], &f[2])) {
                    Sign::Same => "agrees (no significant difference)",
                    _ => "differs",
                },
                "BC3 heats the bottom as well as the top: the expansion load is spread over the height instead of concentrated at the top, with the same packing and stroke.".into(),
            );
            let max = f.iter().map(|x| x.value).fold(f64::NEG_INFINITY, f64::max);
            let b4 = &f[3];
            let clear = (0..3).all(|i| sign(b4.value - f[i].value, u2(b4, &f[i])) == Sign::Larger);
            row(
                "Biaxial compaction (BC4, top and right walls moving) gives the most uniform contact forces (6.6.3, 7)",
                format!(
                    "at {}: {}",
                    mpa(p),
                    list(
                        &bcs.iter().zip(&f).map(|((k, _), x)| (k.to_string(), x.value)).collect::<Vec<_>>(),
                        3
                    )
                ),
                if clear {
                    "agrees"
                } else if b4.value == max {
                    "largest, not significantly"
                } else {
                    "differs"
                },
                "The top-wall stress of BC4 is one of two loaded directions; the forces are shared by chains along both axes.".into(),
            );
        }
        let gb: Vec<(String, f64)> = bcs.iter().filter_map(|(k, c)| Some((k.to_string(), c.gamma()?.value))).collect();
        if gb.len() == 4 {
            let (lo, hi) = gb
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, v)| (l.min(*v), h.max(*v)));
            row(
                "Heat distributions do not vary significantly among the four boundary conditions (6.6.3, figure 6.29)",
                format!("exponents {} (spread {:.2})", list(&gb, 2), hi - lo),
                if hi - lo < 0.5 { "agrees" } else { "differs" },
                "Which walls are hot sets where heat enters and leaves; with the same packing the network is nearly the same, so q/<q> changes only where the heat paths change direction (BC2 and BC4 take heat in from the sides).".into(),
            );
        }
    }

    // 12. the 3D question, seed by seed as the 2D one (row 3)
    let cubes = seed_pairs(all, "cube3d_493K", "cube3d_athermal", o.cube_seeds);
    let (strain, stress) = differences(&cubes);
    if let Some(&(h1, a1)) = cubes.first().filter(|_| !strain.is_empty()) {
        let ps = paired(&strain);
        let (eq, at_stress) = if stress.is_empty() {
            ("the stress ranges do not overlap".to_string(), "")
        } else {
            let pp = paired(&stress);
            (
                format!("at equal stress {} ({})", show(&stress), pp.show(stress.len())),
                if pp.sign() == Sign::Same {
                    " At equal top-wall stress the difference is within its uncertainty: as in 2D, heating between walls that do not give way acts on the force distribution as extra compression."
                } else {
                    " At equal top-wall stress the difference remains: heating changes the 3D force distribution beyond the extra compression."
                },
            )
        };
        let betas = |c: &Outcome| c.beta().map_or("-".into(), |b| format!("{:.3}", b.value));
        row(
            "Future work (7): the same study in 3D. Does beta fall with heating there too?",
            format!(
                "cubes of {} spheres, {} packings; 493 K minus athermal at equal strain, seed by seed: {} ({}); {eq}. Seed 1: athermal {}, 493 K {}",
                a1.particles,
                strain.len(),
                show(&strain),
                ps.show(strain.len()),
                betas(a1),
                betas(h1)
            ),
            match ps.sign() {
                Sign::Smaller => "yes, it falls",
                Sign::Larger => "no: it rises, as in 2D",
                Sign::Same => "no significant change",
            },
            format!("Each heated and athermal pair shares its packing up to jamming; the uncertainty is the standard error over the packings (one packing: the two fits' errors), and a difference counts beyond the 95% Student t interval over the packings.{at_stress} The issue asks for ~20k spheres; the size run here and why is in docs/beds.md."),
        );
    }
}
