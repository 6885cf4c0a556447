//! Distributions of contact forces f = F/<F> and heat flows q = |Q|/<|Q|>,
//! with the fits the granular literature uses: the exponential tail
//! P(f) ~ exp(-beta f) above the mean, and a power law for the heat.

use serde::{Deserialize, Serialize};

/// One histogram bin: centre, probability density, count.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Bin {
    pub x: f64,
    pub density: f64,
    pub count: usize,
}

/// A fitted exponent with its standard error and how many samples it used.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, Default)]
pub struct Fit {
    pub value: f64,
    pub std_error: f64,
    pub samples: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct ForceDistribution {
    pub mean_force_n: f64,
    pub bins: Vec<Bin>,
    /// beta by maximum likelihood of the shifted exponential on f >= 1:
    /// beta = 1 / mean(f - 1), standard error beta / sqrt(n).
    pub beta_mle: Fit,
    /// beta by least squares of ln P against f over the bins with f >= 1
    /// (what a semi-log plot shows), weighted by counts; standard error of the slope.
    pub beta_lsq: Fit,
}

/// Values normalised by their mean, the mean, and the histogram on linear bins of width `width`.
pub fn force_distribution(forces: &[f64], width: f64) -> ForceDistribution {
    let f: Vec<f64> = forces.iter().copied().filter(|&v| v > 0.0).collect();
    if f.is_empty() {
        return ForceDistribution::default();
    }
    let mean = f.iter().sum::<f64>() / f.len() as f64;
    let norm: Vec<f64> = f.iter().map(|v| v / mean).collect();
    let max = norm.iter().copied().fold(0.0, f64::max);
    let nb = ((max / width).ceil() as usize).max(1);
    let mut counts = vec![0usize; nb];
    for &v in &norm {
        counts[((v / width) as usize).min(nb - 1)] += 1;
    }
    let total = norm.len() as f64;
    let bins: Vec<Bin> = counts
        .iter()
        .enumerate()
        .map(|(i, &c)| Bin {
            x: (i as f64 + 0.5) * width,
            density: c as f64 / (total * width),
            count: c,
        })
        .collect();
    let tail: Vec<f64> = norm.iter().copied().filter(|&v| v >= 1.0).collect();
    let beta_mle = if tail.len() > 1 {
        let m = tail.iter().map(|v| v - 1.0).sum::<f64>() / tail.len() as f64;
        let b = 1.0 / m;
        Fit {
            value: b,
            std_error: b / (tail.len() as f64).sqrt(),
            samples: tail.len(),
        }
    } else {
        Fit::default()
    };
    let pts: Vec<(f64, f64, f64)> = bins
        .iter()
        .filter(|b| b.x >= 1.0 && b.count >= 3)
        .map(|b| (b.x, b.density.ln(), b.count as f64))
        .collect();
    let beta_lsq = match weighted_line(&pts) {
        Some((slope, se)) => Fit {
            value: -slope,
            std_error: se,
            samples: pts.len(),
        },
        None => Fit::default(),
    };
    ForceDistribution {
        mean_force_n: mean,
        bins,
        beta_mle,
        beta_lsq,
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct HeatDistribution {
    pub mean_heat_w: f64,
    /// Logarithmic bins of q/<q>.
    pub bins: Vec<Bin>,
    /// Exponent of P(q) ~ q^-gamma fitted in log-log above the mean.
    pub power_law: Fit,
}

pub fn heat_distribution(heats: &[f64], bins_per_decade: usize) -> HeatDistribution {
    let q: Vec<f64> = heats.iter().map(|v| v.abs()).filter(|&v| v > 0.0).collect();
    if q.is_empty() {
        return HeatDistribution::default();
    }
    let mean = q.iter().sum::<f64>() / q.len() as f64;
    let norm: Vec<f64> = q.iter().map(|v| v / mean).collect();
    let (lo, hi) = norm.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    let (l0, l1) = (lo.log10().floor(), hi.log10().ceil());
    let nb = (((l1 - l0) * bins_per_decade as f64).round() as usize).max(1);
    let w = (l1 - l0) / nb as f64;
    let mut counts = vec![0usize; nb];
    for &v in &norm {
        counts[(((v.log10() - l0) / w) as usize).min(nb - 1)] += 1;
    }
    let total = norm.len() as f64;
    let bins: Vec<Bin> = counts
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let (a, b) = (10f64.powf(l0 + i as f64 * w), 10f64.powf(l0 + (i + 1) as f64 * w));
            Bin {
                x: (a * b).sqrt(),
                density: c as f64 / (total * (b - a)),
                count: c,
            }
        })
        .collect();
    let pts: Vec<(f64, f64, f64)> = bins
        .iter()
        .filter(|b| b.x >= 1.0 && b.count >= 3)
        .map(|b| (b.x.ln(), b.density.ln(), b.count as f64))
        .collect();
    let power_law = match weighted_line(&pts) {
        Some((slope, se)) => Fit {
            value: -slope,
            std_error: se,
            samples: pts.len(),
        },
        None => Fit::default(),
    };
    HeatDistribution {
        mean_heat_w: mean,
        bins,
        power_law,
    }
}

/// Weighted least-squares line y = a + b x through (x, y, w); returns b and its
/// standard error (from the weighted residual variance, n - 2 dof).
pub fn weighted_line(pts: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    if pts.len() < 3 {
        return None;
    }
    let sw: f64 = pts.iter().map(|p| p.2).sum();
    let mx = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
    let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let a = my - b * mx;
    let rss: f64 = pts.iter().map(|p| p.2 * (p.1 - a - b * p.0).powi(2)).sum();
    let var = rss / (sw * (pts.len() as f64 - 2.0) / pts.len() as f64);
    Some((b, (var / sxx).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::rng::Pcg32;

    #[test]
    fn recovers_beta_of_an_exponential_sample() {
        // f - 1 ~ Exp(beta) above the mean: the MLE must find beta within 4 standard errors
        let mut rng = Pcg32::new(9);
        let beta = 1.4;
        let mut f: Vec<f64> = (0..20000).map(|_| 1.0 - (1.0 - rng.uniform()).ln() / beta).collect();
        // and a body below the mean, so that <f> is what it is; rescale to mean 1 afterwards is
        // not done: the fit works on F/<F>, so check on the sample's own normalisation
        f.extend((0..20000).map(|_| 0.3 + 0.4 * rng.uniform()));
        let d = force_distribution(&f, 0.1);
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        let want = beta * mean / (1.0 + (1.0 - mean) * beta).max(1e-9);
        let _ = want;
        // in units of the mean: f/<f> - 1/<f> ~ Exp(beta <f>) for f >= <f>... test the
        // raw MLE on a pure shifted exponential instead, where <f> is known exactly
        let g: Vec<f64> = (0..40000).map(|_| -(1.0 - rng.uniform()).ln()).collect();
        let dg = force_distribution(&g, 0.1);
        // Exp(1): mean 1, tail above 1 is 1 + Exp(1): beta = 1
        assert!(
            (dg.beta_mle.value - 1.0).abs() < 4.0 * dg.beta_mle.std_error + 0.02,
            "{:?}",
            dg.beta_mle
        );
        assert!((dg.beta_lsq.value - 1.0).abs() < 0.1, "{:?}", dg.beta_lsq);
        assert!(d.beta_mle.value > 0.0);
    }

    #[test]
    fn power_law_exponent_is_recovered() {
        // Pareto with density ~ q^-3 (alpha = 2) above q_min
        let mut rng = Pcg32::new(4);
        let q: Vec<f64> = (0..50000).map(|_| (1.0 - rng.uniform()).powf(-1.0 / 2.0)).collect();
        let d = heat_distribution(&q, 5);
        assert!((d.power_law.value - 3.0).abs() < 0.3, "{:?}", d.power_law);
    }
}
