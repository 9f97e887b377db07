//! The closed-form correlation filter (paper eqs. 8, 9 and 11; docs/algorithm.md §6, §9).
//!
//! Spectra of `D` channels are stored channel after channel, each with `bins` half-spectrum bins
//! (see [`crate::fourier`]). The denominator is summed over channels (`den_per_channel = false`),
//! so only its channel sum is kept: blending the sum with γ equals summing the blended channels.

use crate::fourier::{Fft2, C32};
use crate::image::ImageBuf;

/// `out[k] += Σ_d |spec_d[k]|²`, the channel-summed energy of a multi-channel spectrum.
pub fn add_energy(spec: &[C32], bins: usize, out: &mut [f32]) {
    #[cfg(x86_simd)]
    if crate::simd::use_avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time by `use_avx2`).
        return unsafe { add_energy_avx2(spec, bins, out) };
    }
    add_energy_body(spec, bins, out);
}

#[cfg(x86_simd)]
#[target_feature(enable = "avx2")]
unsafe fn add_energy_avx2(spec: &[C32], bins: usize, out: &mut [f32]) {
    add_energy_body(spec, bins, out);
}

#[inline(always)]
fn add_energy_body(spec: &[C32], bins: usize, out: &mut [f32]) {
    for chan in spec.chunks_exact(bins) {
        for (o, v) in out.iter_mut().zip(chan) {
            *o += v.norm_sqr();
        }
    }
}

/// `cropFilterResponse` (docs/algorithm.md §6.2): the `n × n` window (`n = out.width`) of the
/// circular response `plane` (`size = [h, w]`) centred on the label's peak cell, offset `k` taken
/// at index `(k − 1) mod size`, as the labels are placed (§3.2).
pub fn crop_filter_response(plane: &[f32], size: [usize; 2], out: &mut ImageBuf<f32>) {
    let n = out.width;
    let [h, w] = size;
    let half = (n as i64 - 1) / 2;
    for a in 0..n {
        let r = (a as i64 - half - 1).rem_euclid(h as i64) as usize;
        for b in 0..n {
            let c = (b as i64 - half - 1).rem_euclid(w as i64) as usize;
            out.data[a * n + b] = plane[r * w + c];
        }
    }
}

/// Numerator `hf_num` (per channel) and channel-summed denominator `Σ_d hf_den` of the filter.
#[derive(Debug, Clone)]
pub struct CorrelationFilter {
    bins: usize,
    num: Vec<C32>,
    den: Vec<f32>,
    new_den: Vec<f32>,
}

impl CorrelationFilter {
    /// A zero filter of `channels × bins`.
    pub fn new(channels: usize, bins: usize) -> Self {
        CorrelationFilter {
            bins,
            num: vec![C32::default(); channels * bins],
            den: vec![0.0; bins],
            new_den: vec![0.0; bins],
        }
    }

    /// Eq. (8)'s terms of one frame, blended by eq. (9) (assigned when `rate` is `None`):
    /// `N = conj(ŷ_c)⊙x̂ + extra_num`, `D = Σ_d |x̂_d|² + extra_den`, where the extras carry the
    /// first-frame, memory and context terms.
    pub fn learn(
        &mut self,
        x: &[C32],
        yc: &[C32],
        extra_num: Option<&[C32]>,
        extra_den: Option<&[f32]>,
        rate: Option<f32>,
    ) {
        #[cfg(x86_simd)]
        if crate::simd::use_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time by `use_avx2`).
            return unsafe { self.learn_avx2(x, yc, extra_num, extra_den, rate) };
        }
        self.learn_body(x, yc, extra_num, extra_den, rate);
    }

    #[cfg(x86_simd)]
    #[target_feature(enable = "avx2")]
    unsafe fn learn_avx2(
        &mut self,
        x: &[C32],
        yc: &[C32],
        extra_num: Option<&[C32]>,
        extra_den: Option<&[f32]>,
        rate: Option<f32>,
    ) {
        self.learn_body(x, yc, extra_num, extra_den, rate);
    }

    #[inline(always)]
    fn learn_body(
        &mut self,
        x: &[C32],
        yc: &[C32],
        extra_num: Option<&[C32]>,
        extra_den: Option<&[f32]>,
        rate: Option<f32>,
    ) {
        let bins = self.bins;
        let (keep, take) = match rate {
            Some(g) => (1.0 - g, g),
            None => (0.0, 1.0),
        };
        for (d, (num, xd)) in self
            .num
            .chunks_exact_mut(bins)
            .zip(x.chunks_exact(bins))
            .enumerate()
        {
            let extra = extra_num.map(|e| &e[d * bins..(d + 1) * bins]);
            for k in 0..bins {
                let mut n = yc[k].conj() * xd[k];
                if let Some(e) = extra {
                    n += e[k];
                }
                num[k] = num[k] * keep + n * take;
            }
        }
        self.new_den.iter_mut().for_each(|v| *v = 0.0);
        add_energy_body(x, bins, &mut self.new_den);
        if let Some(e) = extra_den {
            for (v, e) in self.new_den.iter_mut().zip(e) {
                *v += e;
            }
        }
        for (d, n) in self.den.iter_mut().zip(&self.new_den) {
            *d = *d * keep + n * take;
        }
    }

    /// The numerator `hf_num`, channel after channel.
    pub fn numerator(&self) -> &[C32] {
        &self.num
    }

    /// The channel-summed denominator `Σ_d hf_den`.
    pub fn denominator(&self) -> &[f32] {
        &self.den
    }

    /// Eq. (11) by linearity, one spectrum for all channels:
    /// `Σ_d c_d·conj(ĥ_d)⊙ẑ_d` with `ĥ_d = hf_num_d / (Σ hf_den + λ1)`.
    pub fn response_spectrum(&self, z: &[C32], weights: &[f32], lambda1: f32, out: &mut [C32]) {
        #[cfg(x86_simd)]
        if crate::simd::use_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time by `use_avx2`).
            return unsafe { self.response_spectrum_avx2(z, weights, lambda1, out) };
        }
        self.response_spectrum_body(z, weights, lambda1, out);
    }

    #[cfg(x86_simd)]
    #[target_feature(enable = "avx2")]
    unsafe fn response_spectrum_avx2(
        &self,
        z: &[C32],
        weights: &[f32],
        lambda1: f32,
        out: &mut [C32],
    ) {
        self.response_spectrum_body(z, weights, lambda1, out);
    }

    #[inline(always)]
    fn response_spectrum_body(&self, z: &[C32], weights: &[f32], lambda1: f32, out: &mut [C32]) {
        let bins = self.bins;
        out.iter_mut().for_each(|v| *v = C32::default());
        for ((num, zd), &c) in self
            .num
            .chunks_exact(bins)
            .zip(z.chunks_exact(bins))
            .zip(weights)
        {
            for k in 0..bins {
                out[k] += num[k].conj() * zd[k] * c;
            }
        }
        for (o, d) in out.iter_mut().zip(&self.den) {
            *o /= d + lambda1;
        }
    }

    /// Per channel, `max_px real(ifft2(conj(ĥ_d)⊙x̂_d))`: the input of eq. (10).
    pub fn channel_peaks(
        &self,
        x: &[C32],
        lambda1: f32,
        fft: &mut Fft2,
        spec: &mut [C32],
        plane: &mut [f32],
        peaks: &mut [f32],
    ) {
        #[cfg(x86_simd)]
        if crate::simd::use_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time by `use_avx2`).
            return unsafe { self.channel_peaks_avx2(x, lambda1, fft, spec, plane, peaks) };
        }
        self.channel_peaks_body(x, lambda1, fft, spec, plane, peaks);
    }

    #[cfg(x86_simd)]
    #[target_feature(enable = "avx2")]
    unsafe fn channel_peaks_avx2(
        &self,
        x: &[C32],
        lambda1: f32,
        fft: &mut Fft2,
        spec: &mut [C32],
        plane: &mut [f32],
        peaks: &mut [f32],
    ) {
        self.channel_peaks_body(x, lambda1, fft, spec, plane, peaks);
    }

    #[inline(always)]
    fn channel_peaks_body(
        &self,
        x: &[C32],
        lambda1: f32,
        fft: &mut Fft2,
        spec: &mut [C32],
        plane: &mut [f32],
        peaks: &mut [f32],
    ) {
        let bins = self.bins;
        for ((num, xd), peak) in self
            .num
            .chunks_exact(bins)
            .zip(x.chunks_exact(bins))
            .zip(peaks)
        {
            channel_spectrum(num, xd, &self.den, lambda1, &mut spec[..bins]);
            fft.inverse(spec, plane);
            *peak = max_of(plane);
        }
    }
}

/// `values.iter().fold(−∞, f32::max)`, eight running maxima at a time: the maximum of the
/// values other than NaN is exact in any order, so the result is the fold's.
#[inline(always)]
fn max_of(values: &[f32]) -> f32 {
    let mut m = [f32::NEG_INFINITY; 8];
    let mut chunks = values.chunks_exact(8);
    for c in &mut chunks {
        for (m, &v) in m.iter_mut().zip(c) {
            *m = m.max(v);
        }
    }
    let tail = chunks.remainder().iter().copied();
    m.into_iter().chain(tail).fold(f32::NEG_INFINITY, f32::max)
}

/// `spec = conj(num)⊙x / (den + λ1)`: one channel's `conj(ĥ_d)⊙x̂_d` ([`CorrelationFilter::channel_peaks`]).
#[inline(always)]
fn channel_spectrum(num: &[C32], x: &[C32], den: &[f32], lambda1: f32, spec: &mut [C32]) {
    for (((s, n), x), d) in spec.iter_mut().zip(num).zip(x).zip(den) {
        *s = n.conj() * x / (d + lambda1);
    }
}

/// Test samples: the transform of `size`, the spectra of the single-channel plane `x` and of a
/// Gaussian label of σ = 1 cell.
#[cfg(test)]
pub(crate) fn test_spectra(size: [usize; 2], x: &[f32]) -> (Fft2, Vec<C32>, Vec<C32>) {
    let mut fft = Fft2::new(size);
    let n = fft.spectrum_len();
    let y = crate::labels::gaussian_response(size, 1.0, 1.0);
    let (mut xs, mut ys) = (vec![C32::default(); n], vec![C32::default(); n]);
    fft.forward(x, &mut xs);
    fft.forward(&y, &mut ys);
    (fft, xs, ys)
}

/// A textured 8×6 test plane.
#[cfg(test)]
pub(crate) fn test_plane() -> Vec<f32> {
    (0..48).map(|i| ((i * 7 % 13) as f32) - 6.0).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_channel_filter_recovers_the_label_on_its_training_sample() {
        // With one sample, ĥ = conj(ŷ)x̂/(|x̂|² + λ) and conj(ĥ)x̂ ≈ ŷ: the response is the label.
        let size = [8, 6];
        let y = crate::labels::gaussian_response(size, 1.0, 1.0);
        let (mut fft, xs, ys) = test_spectra(size, &test_plane());
        let n = fft.spectrum_len();
        let mut f = CorrelationFilter::new(1, n);
        f.learn(&xs, &ys, None, None, None);
        let mut r = vec![C32::default(); n];
        f.response_spectrum(&xs, &[1.0], 1e-6, &mut r);
        let mut resp = vec![0.0; 48];
        fft.inverse(&r, &mut resp);
        for (a, b) in resp.iter().zip(&y) {
            assert!((a - b).abs() < 1e-3, "{a} vs {b}");
        }
        // The channel peak is the label's peak, 1.
        let (mut spec, mut plane, mut peaks) = (vec![C32::default(); n], vec![0.0; 48], [0.0f32]);
        f.channel_peaks(&xs, 1e-6, &mut fft, &mut spec, &mut plane, &mut peaks);
        assert!((peaks[0] - 1.0).abs() < 1e-3);
    }

    #[test]
    fn learning_rate_blends_numerator_and_denominator() {
        let mut f = CorrelationFilter::new(1, 1);
        let one = [C32::new(1.0, 0.0)];
        f.learn(&[C32::new(2.0, 0.0)], &one, None, Some(&[1.0]), None);
        assert_eq!((f.num[0].re, f.den[0]), (2.0, 5.0));
        f.learn(
            &[C32::new(4.0, 0.0)],
            &one,
            Some(&[C32::new(1.0, 0.0)]),
            None,
            Some(0.25),
        );
        // num = 0.75·2 + 0.25·(4 + 1); den = 0.75·5 + 0.25·16.
        assert_eq!((f.num[0].re, f.den[0]), (2.75, 7.75));
    }
}
