//! Complex FFTs of eight signals at once, one signal per SIMD lane: a mixed-radix Stockham
//! autosort FFT whose every operation acts on eight lanes, so it is vectorised whatever the
//! length and needs no bit reversal. [`super::Fft2`] uses it for its rows (two real rows per
//! complex signal) and [`super::RealDft`] for the scale filter's transform along the scales.

/// Signals transformed together.
pub(crate) const LANES: usize = 8;

/// One value of each of the eight signals.
pub(crate) type Lanes = [f32; LANES];

/// Largest prime factor a length may have (factors are done as direct odd-length DFTs, whose
/// cost grows with the square of the factor).
pub(crate) const MAX_FACTOR: usize = 61;

/// Lane-wise `a + b` (and below `a − b`, `a·c`), shared with the row transforms of `super`.
#[inline(always)]
pub(super) fn add(a: Lanes, b: Lanes) -> Lanes {
    std::array::from_fn(|l| a[l] + b[l])
}

#[inline(always)]
pub(super) fn sub(a: Lanes, b: Lanes) -> Lanes {
    std::array::from_fn(|l| a[l] - b[l])
}

#[inline(always)]
pub(super) fn scale(a: Lanes, c: f32) -> Lanes {
    std::array::from_fn(|l| a[l] * c)
}

/// One pass of the FFT: a radix-`r` butterfly over the current sub-length `r·m`, `s` signals
/// of that sub-length interleaved (`s` = product of the earlier radices).
#[derive(Debug, Clone)]
struct Stage {
    r: usize,
    m: usize,
    s: usize,
    /// `W^{p·u}`, `W = e^{−2πi/(r·m)}`, for `p < m` (outer) and `u = 1..r` (inner): `(cos, sin)`.
    twiddles: Vec<(f32, f32)>,
    /// For odd `r ≥ 3`: `cos(2πjk/r)`, `sin(2πjk/r)` for `k, j = 1..=(r−1)/2` (`k` outer).
    cos: Vec<f32>,
    sin: Vec<f32>,
}

/// Forward complex FFT (unnormalised, `X_k = Σ_t x_t e^{−2πitk/n}`) of eight signals of length
/// `n`, stored as separate real and imaginary parts, one `Lanes` per sample.
#[derive(Debug, Clone)]
pub(crate) struct LaneFft {
    n: usize,
    stages: Vec<Stage>,
    /// Ping-pong buffers of the stages.
    re: Vec<Lanes>,
    im: Vec<Lanes>,
}

/// The radices of `n`: fours first, then a two, then the odd primes in increasing order; `None`
/// if a prime factor exceeds [`MAX_FACTOR`].
fn radices(mut n: usize) -> Option<Vec<usize>> {
    let mut out = Vec::new();
    while n % 4 == 0 {
        out.push(4);
        n /= 4;
    }
    if n % 2 == 0 {
        out.push(2);
        n /= 2;
    }
    let mut p = 3;
    while n > 1 {
        if p > MAX_FACTOR {
            return None;
        }
        while n % p == 0 {
            out.push(p);
            n /= p;
        }
        p += 2;
    }
    Some(out)
}

impl LaneFft {
    /// The plan of length `n ≥ 1`, or `None` when `n` has a prime factor above [`MAX_FACTOR`].
    pub(crate) fn new(n: usize) -> Option<Self> {
        if n == 0 {
            return None;
        }
        let rs = radices(n)?;
        let mut stages = Vec::with_capacity(rs.len());
        let (mut len, mut s) = (n, 1);
        let angle = |num: usize, den: usize| 2.0 * std::f64::consts::PI * num as f64 / den as f64;
        for &r in &rs {
            let m = len / r;
            let mut twiddles = Vec::with_capacity(m * (r - 1));
            for p in 0..m {
                for u in 1..r {
                    let a = angle((p * u) % len, len);
                    twiddles.push((a.cos() as f32, -a.sin() as f32));
                }
            }
            let (mut cos, mut sin) = (Vec::new(), Vec::new());
            if r % 2 == 1 {
                let half = (r - 1) / 2;
                for k in 1..=half {
                    for j in 1..=half {
                        let a = angle((j * k) % r, r);
                        cos.push(a.cos() as f32);
                        sin.push(a.sin() as f32);
                    }
                }
            }
            stages.push(Stage {
                r,
                m,
                s,
                twiddles,
                cos,
                sin,
            });
            len = m;
            s *= r;
        }
        let z = |k: usize| vec![[0.0f32; LANES]; k];
        Some(LaneFft {
            n,
            stages,
            re: z(n),
            im: z(n),
        })
    }

    /// The forward transform of `re + i·im` (each `n` long), in place.
    #[inline(always)]
    pub(crate) fn forward(&mut self, re: &mut [Lanes], im: &mut [Lanes]) {
        let n = self.n;
        let (re, im) = (&mut re[..n], &mut im[..n]);
        let LaneFft {
            stages,
            re: tre,
            im: tim,
            ..
        } = self;
        let (tre, tim) = (&mut tre[..n], &mut tim[..n]);
        // Even passes read the caller's buffers and write the scratch; odd passes the reverse.
        for (i, st) in stages.iter().enumerate() {
            if i % 2 == 0 {
                pass(st, [&*re, &*im], [&mut *tre, &mut *tim]);
            } else {
                pass(st, [&*tre, &*tim], [&mut *re, &mut *im]);
            }
        }
        if stages.len() % 2 == 1 {
            re.copy_from_slice(tre);
            im.copy_from_slice(tim);
        }
    }

    /// The inverse transform (unnormalised, `x_t = Σ_k X_k e^{+2πitk/n}`), in place: the forward
    /// transform with real and imaginary parts exchanged on the way in and out.
    #[inline(always)]
    pub(crate) fn inverse(&mut self, re: &mut [Lanes], im: &mut [Lanes]) {
        self.forward(im, re);
    }
}

/// One Stockham pass: for `p < m`, `q < s`, the `r` inputs `x[q + s·(p + t·m)]` go through an
/// `r`-point DFT, output `u` is multiplied by `W^{p·u}` and stored at `y[q + s·(r·p + u)]`.
/// Every radix is a compile-time constant of its butterfly: 2 and 4 written out by hand, the odd
/// primes with the symmetric sums of [`pass_odd_reg`].
#[inline(always)]
fn pass(st: &Stage, x: [&[Lanes]; 2], y: [&mut [Lanes]; 2]) {
    match st.r {
        2 => pass_small::<2>(st, x, y),
        4 => pass_small::<4>(st, x, y),
        3 => pass_odd_reg::<3>(st, x, y),
        5 => pass_odd_reg::<5>(st, x, y),
        7 => pass_odd_reg::<7>(st, x, y),
        11 => pass_odd_reg::<11>(st, x, y),
        13 => pass_odd_reg::<13>(st, x, y),
        17 => pass_odd_reg::<17>(st, x, y),
        19 => pass_odd_reg::<19>(st, x, y),
        23 => pass_odd_reg::<23>(st, x, y),
        29 => pass_odd_reg::<29>(st, x, y),
        31 => pass_odd_reg::<31>(st, x, y),
        37 => pass_odd_reg::<37>(st, x, y),
        41 => pass_odd_reg::<41>(st, x, y),
        43 => pass_odd_reg::<43>(st, x, y),
        47 => pass_odd_reg::<47>(st, x, y),
        53 => pass_odd_reg::<53>(st, x, y),
        59 => pass_odd_reg::<59>(st, x, y),
        61 => pass_odd_reg::<61>(st, x, y),
        r => {
            unreachable!("radix {r}: `radices` yields only 2, 4 and odd primes up to {MAX_FACTOR}")
        }
    }
}

/// `b·w` for the complex lanes `b = (re, im)` and the scalar `w = (c, s)`.
#[inline(always)]
fn twiddle([br, bi]: [Lanes; 2], (c, sn): (f32, f32)) -> [Lanes; 2] {
    [
        std::array::from_fn(|l| br[l] * c - bi[l] * sn),
        std::array::from_fn(|l| br[l] * sn + bi[l] * c),
    ]
}

/// The `R`-point forward DFT of `a` (`R` = 2 or 4).
#[inline(always)]
fn small_dft<const R: usize>(a: [[Lanes; 2]; R]) -> [[Lanes; 2]; R] {
    let mut b = [[[0.0f32; LANES]; 2]; R];
    match R {
        2 => {
            b[0] = [add(a[0][0], a[1][0]), add(a[0][1], a[1][1])];
            b[1] = [sub(a[0][0], a[1][0]), sub(a[0][1], a[1][1])];
        }
        4 => {
            let t0 = [add(a[0][0], a[2][0]), add(a[0][1], a[2][1])];
            let t1 = [sub(a[0][0], a[2][0]), sub(a[0][1], a[2][1])];
            let t2 = [add(a[1][0], a[3][0]), add(a[1][1], a[3][1])];
            let t3 = [sub(a[1][0], a[3][0]), sub(a[1][1], a[3][1])];
            b[0] = [add(t0[0], t2[0]), add(t0[1], t2[1])];
            b[2] = [sub(t0[0], t2[0]), sub(t0[1], t2[1])];
            // ω₄ = −i: output 1 is t1 − i·t3, output 3 is t1 + i·t3.
            b[1] = [add(t1[0], t3[1]), sub(t1[1], t3[0])];
            b[3] = [sub(t1[0], t3[1]), add(t1[1], t3[0])];
        }
        _ => unreachable!("small_dft takes radix 2 or 4"),
    }
    b
}

/// [`pass`] for radix 2 or 4.
#[inline(always)]
fn pass_small<const R: usize>(st: &Stage, [xr, xi]: [&[Lanes]; 2], [yr, yi]: [&mut [Lanes]; 2]) {
    let (m, s) = (st.m, st.s);
    for p in 0..m {
        let tw = &st.twiddles[p * (R - 1)..][..R - 1];
        let (out_r, out_i) = (&mut yr[p * R * s..][..R * s], &mut yi[p * R * s..][..R * s]);
        for q in 0..s {
            let mut a = [[[0.0f32; LANES]; 2]; R];
            for (t, at) in a.iter_mut().enumerate() {
                let i = (t * m + p) * s + q;
                *at = [xr[i], xi[i]];
            }
            let b = small_dft::<R>(a);
            out_r[q] = b[0][0];
            out_i[q] = b[0][1];
            for u in 1..R {
                // W^0 = 1: the first column of twiddles is skipped (the whole last pass).
                let [vr, vi] = if p == 0 {
                    b[u]
                } else {
                    twiddle(b[u], tw[u - 1])
                };
                out_r[u * s + q] = vr;
                out_i[u * s + q] = vi;
            }
        }
    }
}

/// [`pass`] for an odd prime radix `R`: the `R`-point DFT through the symmetric sums
/// `u_j = a_j + a_{R−j}` and differences `v_j = a_j − a_{R−j}`,
/// `b_k = a_0 + Σ_j u_j·cos(2πjk/R) − i·Σ_j v_j·sin(2πjk/R)` and `b_{R−k}` with `+i` (terms in
/// order of `j`), on a local copy of the butterfly's inputs, each output twiddled and stored as
/// soon as it is formed (no output array to fill first).
#[inline(always)]
fn pass_odd_reg<const R: usize>(st: &Stage, [xr, xi]: [&[Lanes]; 2], [yr, yi]: [&mut [Lanes]; 2]) {
    let (m, s) = (st.m, st.s);
    let half = (R - 1) / 2;
    for pi in 0..m {
        let tw = &st.twiddles[pi * (R - 1)..][..R - 1];
        let (out_r, out_i) = (
            &mut yr[pi * R * s..][..R * s],
            &mut yi[pi * R * s..][..R * s],
        );
        for q in 0..s {
            let mut a = [[[0.0f32; LANES]; 2]; R];
            for (t, at) in a.iter_mut().enumerate() {
                let i = (t * m + pi) * s + q;
                *at = [xr[i], xi[i]];
            }
            // The sums in the lower half of `a` (`a_j ← u_j`), the differences in the upper
            // (`a_{R−j} ← v_j`).
            let x0 = a[0];
            let mut sum = x0;
            for j in 1..=half {
                let (x, y) = (a[j], a[R - j]);
                let u = [add(x[0], y[0]), add(x[1], y[1])];
                a[R - j] = [sub(x[0], y[0]), sub(x[1], y[1])];
                a[j] = u;
                sum = [add(sum[0], u[0]), add(sum[1], u[1])];
            }
            out_r[q] = sum[0];
            out_i[q] = sum[1];
            for k in 1..=half {
                let (mut p, mut qq) = (x0, [[0.0f32; LANES]; 2]);
                // Rows of the tables with their length a constant (no check per term).
                let (c, sn) = (
                    &st.cos[(k - 1) * half..][..half],
                    &st.sin[(k - 1) * half..][..half],
                );
                for j in 0..half {
                    let (cj, sj) = (c[j], sn[j]);
                    let (u, v) = (a[j + 1], a[R - 1 - j]);
                    p = [add(p[0], scale(u[0], cj)), add(p[1], scale(u[1], cj))];
                    qq = [add(qq[0], scale(v[0], sj)), add(qq[1], scale(v[1], sj))];
                }
                let outputs = [
                    (k, [add(p[0], qq[1]), sub(p[1], qq[0])]),
                    (R - k, [sub(p[0], qq[1]), add(p[1], qq[0])]),
                ];
                for (u, b) in outputs {
                    // W^0 = 1: the first column of twiddles is skipped (the whole last pass).
                    let [vr, vi] = if pi == 0 { b } else { twiddle(b, tw[u - 1]) };
                    out_r[u * s + q] = vr;
                    out_i[u * s + q] = vi;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The odd-radix pass with run-time radix and loop bounds, through scratch buffers (the
    /// code `pass_odd_reg` replaced): the oracle of its bit-for-bit test.
    #[inline(always)]
    fn pass_odd(
        st: &Stage,
        [xr, xi]: [&[Lanes]; 2],
        [yr, yi]: [&mut [Lanes]; 2],
        [a_re, a_im, b_re, b_im]: [&mut [Lanes]; 4],
    ) {
        let (r, m, s) = (st.r, st.m, st.s);
        let (a_re, a_im, b_re, b_im) = (
            &mut a_re[..r],
            &mut a_im[..r],
            &mut b_re[..r],
            &mut b_im[..r],
        );
        for p in 0..m {
            let tw = &st.twiddles[p * (r - 1)..][..r - 1];
            let (out_r, out_i) = (&mut yr[p * r * s..][..r * s], &mut yi[p * r * s..][..r * s]);
            for q in 0..s {
                for t in 0..r {
                    a_re[t] = xr[q + s * (p + t * m)];
                    a_im[t] = xi[q + s * (p + t * m)];
                }
                odd_dft(st, [a_re, a_im], [b_re, b_im]);
                out_r[q] = b_re[0];
                out_i[q] = b_im[0];
                for u in 1..r {
                    let [vr, vi] = if p == 0 {
                        [b_re[u], b_im[u]]
                    } else {
                        twiddle([b_re[u], b_im[u]], tw[u - 1])
                    };
                    out_r[u * s + q] = vr;
                    out_i[u * s + q] = vi;
                }
            }
        }
    }

    /// The forward `r`-point DFT of `a` into `b` for odd `r`, through the symmetric sums
    /// `u_j = a_j + a_{r−j}` and differences `v_j = a_j − a_{r−j}`:
    /// `b_k = a_0 + Σ_j u_j·cos(2πjk/r) − i·Σ_j v_j·sin(2πjk/r)`, `b_{r−k}` with `+i`, terms in order
    /// of `j`. The differences are kept in the upper half of `a` (`a_{r−j} ← v_j`, `a_j ← u_j`).
    #[inline(always)]
    fn odd_dft(st: &Stage, [a_re, a_im]: [&mut [Lanes]; 2], [b_re, b_im]: [&mut [Lanes]; 2]) {
        let r = st.r;
        let half = (r - 1) / 2;
        let (x0r, x0i) = (a_re[0], a_im[0]);
        let (mut s_re, mut s_im) = (x0r, x0i);
        for j in 1..=half {
            let (ur, ui) = (add(a_re[j], a_re[r - j]), add(a_im[j], a_im[r - j]));
            let (vr, vi) = (sub(a_re[j], a_re[r - j]), sub(a_im[j], a_im[r - j]));
            s_re = add(s_re, ur);
            s_im = add(s_im, ui);
            a_re[j] = ur;
            a_im[j] = ui;
            a_re[r - j] = vr;
            a_im[r - j] = vi;
        }
        b_re[0] = s_re;
        b_im[0] = s_im;
        for k in 1..=half {
            let c = &st.cos[(k - 1) * half..][..half];
            let sn = &st.sin[(k - 1) * half..][..half];
            let (mut p_re, mut p_im) = (x0r, x0i);
            let (mut q_re, mut q_im) = ([0.0f32; LANES], [0.0f32; LANES]);
            for j in 0..half {
                let (cj, sj) = (c[j], sn[j]);
                p_re = add(p_re, scale(a_re[j + 1], cj));
                p_im = add(p_im, scale(a_im[j + 1], cj));
                q_re = add(q_re, scale(a_re[r - 1 - j], sj));
                q_im = add(q_im, scale(a_im[r - 1 - j], sj));
            }
            // −i·(q_re + i·q_im) = q_im − i·q_re.
            b_re[k] = add(p_re, q_im);
            b_im[k] = sub(p_im, q_re);
            b_re[r - k] = sub(p_re, q_im);
            b_im[r - k] = add(p_im, q_re);
        }
    }

    /// The f64 DFT of lane `l` (sign −1 forward, +1 inverse).
    fn dft(re: &[Lanes], im: &[Lanes], l: usize, k: usize, sign: f64) -> (f64, f64) {
        let n = re.len();
        let (mut sr, mut si) = (0.0, 0.0);
        for t in 0..n {
            let a = sign * 2.0 * std::f64::consts::PI * ((t * k) % n) as f64 / n as f64;
            let (x, y) = (f64::from(re[t][l]), f64::from(im[t][l]));
            sr += x * a.cos() - y * a.sin();
            si += x * a.sin() + y * a.cos();
        }
        (sr, si)
    }

    fn signal(n: usize) -> (Vec<Lanes>, Vec<Lanes>) {
        let v =
            |t: usize, l: usize, k: usize| ((t * 37 + l * 11 + k * 5) % 101) as f32 / 10.0 - 5.0;
        (
            (0..n)
                .map(|t| std::array::from_fn(|l| v(t, l, 0)))
                .collect(),
            (0..n)
                .map(|t| std::array::from_fn(|l| v(t, l, 3)))
                .collect(),
        )
    }

    #[test]
    fn register_and_scratch_odd_passes_agree_bit_for_bit() {
        // Every odd radix runs `pass_odd_reg`; the scratch pass `pass_odd` (run-time radix)
        // does the same float operations in the same order, so every output bit must agree.
        // n = 53·r (r² from 53 on) puts the radix-r pass first, with twiddles.
        fn check<const R: usize>() {
            let n = if R < 53 { 53 * R } else { R * R };
            let fft = LaneFft::new(n).expect("supported length");
            let st = &fft.stages[0];
            assert_eq!((st.r, st.m), (R, n / R));
            let (re, im) = signal(n);
            let zero = || vec![[0.0f32; LANES]; n];
            let (mut y1r, mut y1i, mut y2r, mut y2i) = (zero(), zero(), zero(), zero());
            pass_odd_reg::<R>(st, [&re, &im], [&mut y1r, &mut y1i]);
            let mut s: Vec<Vec<Lanes>> = (0..4).map(|_| vec![[0.0f32; LANES]; R]).collect();
            let [s0, s1, s2, s3] = &mut s[..] else {
                unreachable!()
            };
            pass_odd(st, [&re, &im], [&mut y2r, &mut y2i], [s0, s1, s2, s3]);
            let bits = |v: &[Lanes]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&y1r), bits(&y2r), "radix {R}, re");
            assert_eq!(bits(&y1i), bits(&y2i), "radix {R}, im");
            assert!(y1r.iter().flatten().any(|&x| x != 0.0));
        }
        check::<3>();
        check::<5>();
        check::<7>();
        check::<11>();
        check::<13>();
        check::<17>();
        check::<19>();
        check::<23>();
        check::<29>();
        check::<31>();
        check::<37>();
        check::<41>();
        check::<43>();
        check::<47>();
        check::<53>();
        check::<59>();
        check::<61>();
    }

    #[test]
    fn factors_into_fours_two_and_odd_primes() {
        assert_eq!(radices(1), Some(vec![]));
        assert_eq!(radices(46), Some(vec![2, 23]));
        assert_eq!(radices(48), Some(vec![4, 4, 3]));
        assert_eq!(radices(50), Some(vec![2, 5, 5]));
        assert_eq!(radices(61), Some(vec![61]));
        assert_eq!(radices(2 * 67), None);
        assert!(LaneFft::new(0).is_none());
    }

    #[test]
    fn forward_and_inverse_match_the_definition() {
        // Every radix path: 1, 2, 4, 3, 5, odd primes alone and mixed with fours and twos.
        for n in [
            1, 2, 3, 4, 5, 7, 8, 12, 16, 23, 28, 30, 31, 32, 35, 36, 37, 43, 46, 47, 50, 51, 61,
            64, 96,
        ] {
            let mut f = LaneFft::new(n).unwrap();
            for (sign, inverse) in [(-1.0, false), (1.0, true)] {
                let (x_re, x_im) = signal(n);
                let (mut re, mut im) = (x_re.clone(), x_im.clone());
                if inverse {
                    f.inverse(&mut re, &mut im);
                } else {
                    f.forward(&mut re, &mut im);
                }
                for l in 0..LANES {
                    for k in 0..n {
                        let (er, ei) = dft(&x_re, &x_im, l, k, sign);
                        let tol = 1e-5 * (n as f64) * 5.0;
                        assert!(
                            (f64::from(re[k][l]) - er).abs() < tol
                                && (f64::from(im[k][l]) - ei).abs() < tol,
                            "n {n} inverse {inverse} lane {l} bin {k}: {} {} vs {er} {ei}",
                            re[k][l],
                            im[k][l]
                        );
                    }
                }
            }
        }
    }
}
