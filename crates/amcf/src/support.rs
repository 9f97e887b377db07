//! The filter's support kept to the target (beyond the paper): the spatial reliability of CSRT
//! (Lukežič et al., CVPR 2017) and the constrained filter of BACF (Kiani Galoogahi et al., ICCV
//! 2017).
//!
//! The closed-form filter of eqs. (8)-(9) is trained on circular shifts of the search patch, so
//! it also learns the background around the target and scores a target far from the window's
//! centre poorly (the boundary effect). Here the filter is the minimiser of the same quadratic
//! under the constraint that it is zero outside a mask `m` (the target's box in cells): per channel, with `A_d` the accumulated numerator and `B` the channel-summed
//! denominator (so that the unconstrained solution is `A_d / B`), a few ADMM iterations of
//!
//! ```text
//! Ĝc = (A_d + μ·Ĝm − L̂) / (B + μ)          the unconstrained step,
//! gm = m ⊙ ifft(Ĝc + L̂/μ),  Ĝm = fft(gm)   the projection onto the support,
//! L̂ ← L̂ + μ·(Ĝc − Ĝm),  μ ← min(β·μ, μmax)
//! ```
//!
//! warm-started from the previous frame's solution. The filter used is `Ĝm`, which satisfies the
//! constraint exactly; the response is `Σ_d c_d·conj(Ĝm_d)⊙ẑ_d`.

use crate::fourier::{Fft2, C32};

/// Growth of the ADMM penalty per iteration (CSRT's β).
const PENALTY_GROWTH: f32 = 3.0;
/// The largest penalty as a multiple of the first.
const PENALTY_MAX_RATIO: f32 = 4.0;

/// A correlation filter constrained to a spatial support, solved from the accumulated numerator
/// and denominator of a [`CorrelationFilter`](crate::filter::CorrelationFilter).
#[derive(Debug, Clone)]
pub struct ConstrainedFilter {
    bins: usize,
    size: [usize; 2],
    /// `Ĝm`, channel after channel.
    spec: Vec<C32>,
    /// The Lagrange multipliers `L̂`, channel after channel.
    lagrange: Vec<C32>,
    /// `m`, row-major `size`, values in `[0, 1]`.
    mask: Vec<f32>,
    gc: Vec<C32>,
    work: Vec<C32>,
    plane: Vec<f32>,
    solved: bool,
}

impl ConstrainedFilter {
    /// A zero filter of `channels` planes of `size = [h, w]` cells, half spectra of `bins` bins,
    /// with the whole plane as its support.
    pub fn new(channels: usize, size: [usize; 2], bins: usize) -> Self {
        ConstrainedFilter {
            bins,
            size,
            spec: vec![C32::default(); channels * bins],
            lagrange: vec![C32::default(); channels * bins],
            mask: vec![1.0; size[0] * size[1]],
            gc: vec![C32::default(); bins],
            work: vec![C32::default(); bins],
            plane: vec![0.0; size[0] * size[1]],
            solved: false,
        }
    }

    /// The support: 1 on the cells whose centre lies in the box of `target` cells (fractional,
    /// `[h, w]`) centred on the plane, grown by `margin` cells on each side; 0 elsewhere.
    pub fn set_centred_box(&mut self, target: [f64; 2], margin: f64) {
        let [h, w] = self.size;
        let inside = |i: usize, n: usize, t: f64| {
            let half = t / 2.0 + margin;
            let centre = n as f64 / 2.0;
            ((i as f64 + 0.5) - centre).abs() <= half
        };
        for r in 0..h {
            let in_r = inside(r, h, target[0]);
            for c in 0..w {
                self.mask[r * w + c] = if in_r && inside(c, w, target[1]) {
                    1.0
                } else {
                    0.0
                };
            }
        }
    }

    /// The support, row-major `[h, w]`.
    pub fn mask(&self) -> &[f32] {
        &self.mask
    }

    /// Whether [`ConstrainedFilter::solve`] has run since the filter was made.
    pub fn is_solved(&self) -> bool {
        self.solved
    }

    /// `iterations` ADMM steps from `num` (channel after channel) and `den` (channel-summed,
    /// `+ lambda`), with the first penalty `penalty × mean(den + lambda)` (so that it follows the
    /// features' energy). The first call starts from the unconstrained solution.
    pub fn solve(
        &mut self,
        num: &[C32],
        den: &[f32],
        lambda: f32,
        iterations: usize,
        penalty: f32,
        fft: &mut Fft2,
    ) {
        let bins = self.bins;
        let mean_den = den.iter().map(|&d| (d + lambda) as f64).sum::<f64>() / bins.max(1) as f64;
        let mu0 = (penalty as f64 * mean_den) as f32;
        if !(mu0.is_finite() && mu0 > 0.0) {
            return;
        }
        if !self.solved {
            // Start from the projection of the unconstrained filter.
            for (a, (g, l)) in num.chunks_exact(bins).zip(
                self.spec
                    .chunks_exact_mut(bins)
                    .zip(self.lagrange.chunks_exact_mut(bins)),
            ) {
                for ((w, a), d) in self.work.iter_mut().zip(a).zip(den) {
                    *w = *a / (d + lambda);
                }
                project(fft, &self.work, &self.mask, &mut self.plane, g);
                l.iter_mut().for_each(|v| *v = C32::default());
            }
            self.solved = true;
        }
        let mut mu = mu0;
        for _ in 0..iterations {
            for (a, (g, l)) in num.chunks_exact(bins).zip(
                self.spec
                    .chunks_exact_mut(bins)
                    .zip(self.lagrange.chunks_exact_mut(bins)),
            ) {
                for (k, gc) in self.gc.iter_mut().enumerate() {
                    *gc = (a[k] + g[k] * mu - l[k]) / (den[k] + lambda + mu);
                    self.work[k] = *gc + l[k] / mu;
                }
                project(fft, &self.work, &self.mask, &mut self.plane, g);
                for ((l, gc), g) in l.iter_mut().zip(&self.gc).zip(g.iter()) {
                    *l += (*gc - *g) * mu;
                }
            }
            mu = (mu * PENALTY_GROWTH).min(mu0 * PENALTY_MAX_RATIO);
        }
    }

    /// `Σ_d c_d·conj(Ĝm_d)⊙ẑ_d` into `out`.
    pub fn response_spectrum(&self, z: &[C32], weights: &[f32], out: &mut [C32]) {
        let bins = self.bins;
        out.iter_mut().for_each(|v| *v = C32::default());
        for ((g, zd), &c) in self
            .spec
            .chunks_exact(bins)
            .zip(z.chunks_exact(bins))
            .zip(weights)
        {
            for k in 0..bins {
                out[k] += g[k].conj() * zd[k] * c;
            }
        }
    }
}

/// `out = fft2(mask ⊙ real(ifft2(spec)))`: a spectrum's projection onto the support (`plane` is
/// scratch of the plane's size).
fn project(fft: &mut Fft2, spec: &[C32], mask: &[f32], plane: &mut [f32], out: &mut [C32]) {
    fft.inverse(spec, plane);
    for (p, m) in plane.iter_mut().zip(mask) {
        *p *= m;
    }
    fft.forward(plane, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{test_plane, test_spectra};

    /// The one-sample model of plane `x`: `(transform, conj(ŷ)⊙x̂, |x̂|²)`.
    fn model(size: [usize; 2], x: &[f32]) -> (Fft2, Vec<C32>, Vec<f32>) {
        let (fft, xs, ys) = test_spectra(size, x);
        let num = xs.iter().zip(&ys).map(|(x, y)| y.conj() * x).collect();
        let den = xs.iter().map(|x| x.norm_sqr()).collect();
        (fft, num, den)
    }

    /// With the whole plane as support the constrained filter is the unconstrained one.
    #[test]
    fn full_support_gives_the_closed_form_filter() {
        let size = [8, 6];
        let (mut fft, num, den) = model(size, &test_plane());
        let n = fft.spectrum_len();
        let mut f = ConstrainedFilter::new(1, size, n);
        f.solve(&num, &den, 1e-3, 3, 1.0, &mut fft);
        for k in 0..n {
            let want = num[k] / (den[k] + 1e-3);
            assert!(
                (f.spec[k] - want).norm() <= 1e-3 * (1.0 + want.norm()),
                "bin {k}"
            );
        }
    }

    /// The solution is zero outside the support, and its response on the training sample peaks
    /// where the label does.
    #[test]
    fn boxed_support_is_respected_and_the_response_peaks_on_the_label() {
        let size = [16, 16];
        // A bright 4×4 square at the centre on a textured background.
        let x: Vec<f32> = (0..256)
            .map(|i| {
                let (r, c) = (i / 16, i % 16);
                let t = if (6..10).contains(&r) && (6..10).contains(&c) {
                    4.0
                } else {
                    0.0
                };
                t + ((i * 7 % 5) as f32 - 2.0) * 0.3
            })
            .collect();
        let y = crate::labels::gaussian_response(size, 1.0, 1.0);
        let (_, xs, _) = test_spectra(size, &x);
        let (mut fft, num, den) = model(size, &x);
        let n = fft.spectrum_len();
        let mut f = ConstrainedFilter::new(1, size, n);
        f.set_centred_box([4.0, 4.0], 1.0);
        assert_eq!(f.mask().iter().filter(|&&m| m > 0.0).count(), 36);
        f.solve(&num, &den, 1e-2, 8, 1.0, &mut fft);
        let mut g = vec![0.0; 256];
        fft.inverse(&f.spec, &mut g);
        for (v, m) in g.iter().zip(f.mask()) {
            if *m == 0.0 {
                assert!(v.abs() < 1e-4, "{v} outside the support");
            }
        }
        let mut r = vec![C32::default(); n];
        f.response_spectrum(&xs, &[1.0], &mut r);
        let mut resp = vec![0.0; 256];
        fft.inverse(&r, &mut resp);
        let best = (0..256)
            .max_by(|&a, &b| resp[a].total_cmp(&resp[b]))
            .unwrap();
        let label_peak = (0..256).max_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
        assert_eq!(best, label_peak);
    }
}
