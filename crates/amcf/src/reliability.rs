//! Knowing when the target is lost (beyond the paper): statistics of the merged response, a
//! confidence scaled by the tracker's own history, and the tracking state derived from it.
//!
//! The merged response's peak alone depends strongly on the sequence (texture, clutter, colour
//! contrast), so a fixed threshold on it separates good from bad frames poorly within a
//! sequence. The measures here compare each frame with the frames the tracker trusted before,
//! the "high-confidence" criterion of LMCF (Wang et al., CVPR 2017): the peak and the average
//! peak-to-correlation energy (APCE) relative to their running means.

/// Sharpness statistics of one response map.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ResponseStats {
    /// Largest value.
    pub peak: f32,
    /// Peak-to-sidelobe ratio `(peak − μ_s)/σ_s` over the map outside a square around the peak
    /// (MOSSE, Bolme et al. 2010).
    pub psr: f32,
    /// Average peak-to-correlation energy `(max − min)² / mean((F − min)²)` (LMCF, eq. 14).
    pub apce: f32,
}

/// The PSR's excluded square has this half-side as a fraction of the map's side.
const SIDELOBE_EXCLUSION: f64 = 1.0 / 8.0;

impl ResponseStats {
    /// The statistics of a `side × side` row-major map whose maximum is at `peak` (row, col).
    pub fn of_map(map: &[f32], side: usize, peak: (usize, usize)) -> Self {
        let n = side * side;
        if n == 0 || map.len() < n {
            return ResponseStats::default();
        }
        let map = &map[..n];
        let peak_v = map[peak.0 * side + peak.1];
        let mut min = f32::INFINITY;
        for &v in map {
            min = min.min(v);
        }
        // Sums in f64: the maps hold up to ~10^4 values of similar size.
        let (mut e, mut s1, mut s2, mut ns) = (0.0f64, 0.0f64, 0.0f64, 0usize);
        let half = ((side as f64 * SIDELOBE_EXCLUSION).round() as usize).max(1);
        for r in 0..side {
            let near_r = r.abs_diff(peak.0) <= half;
            for c in 0..side {
                let v = map[r * side + c] as f64;
                let d = v - min as f64;
                e += d * d;
                if !(near_r && c.abs_diff(peak.1) <= half) {
                    s1 += v;
                    s2 += v * v;
                    ns += 1;
                }
            }
        }
        let range = (peak_v - min) as f64;
        let apce = if e > 0.0 {
            range * range / (e / n as f64)
        } else {
            0.0
        };
        let psr = if ns > 1 {
            let mean = s1 / ns as f64;
            let var = (s2 / ns as f64 - mean * mean).max(0.0);
            if var > 0.0 {
                (peak_v as f64 - mean) / var.sqrt()
            } else {
                0.0
            }
        } else {
            0.0
        };
        ResponseStats {
            peak: peak_v,
            psr: psr as f32,
            apce: apce as f32,
        }
    }
}

/// How the tracker judges its latest box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TrackState {
    /// The response looks like the frames the tracker has trusted so far.
    #[default]
    Tracking,
    /// The response is weaker than usual: occlusion, blur, a look-alike nearby, or drift.
    Uncertain,
    /// The response no longer resembles the target's: the box should not be used.
    Lost,
}

impl TrackState {
    /// `Lost` below `lost_below`, `Uncertain` below `uncertain_below`, else `Tracking` (the
    /// thresholds of [`Params`](crate::Params), calibrated in docs/reliability.md).
    pub fn of_confidence(confidence: f32, lost_below: f32, uncertain_below: f32) -> Self {
        if confidence < lost_below {
            TrackState::Lost
        } else if confidence < uncertain_below {
            TrackState::Uncertain
        } else {
            TrackState::Tracking
        }
    }

    /// Lower-case name: `tracking`, `uncertain`, `lost`.
    pub fn as_str(self) -> &'static str {
        match self {
            TrackState::Tracking => "tracking",
            TrackState::Uncertain => "uncertain",
            TrackState::Lost => "lost",
        }
    }
}

impl std::fmt::Display for TrackState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_spike_on_a_flat_map() {
        // 16×16 zeros with a 1 at (5, 9): min 0, energy Σ(F−min)² = 1, so APCE = 1/(1/256) = 256;
        // the sidelobe (outside the ±2 square) is all zeros: σ = 0, PSR defined as 0.
        let mut m = vec![0.0f32; 256];
        m[5 * 16 + 9] = 1.0;
        let s = ResponseStats::of_map(&m, 16, (5, 9));
        assert_eq!(s.peak, 1.0);
        assert_eq!(s.apce, 256.0);
        assert_eq!(s.psr, 0.0);
    }

    #[test]
    fn psr_and_apce_worked_by_hand() {
        // 8×8 map, half-side round(8/8) = 1: the 3×3 square around the peak (3, 3) is excluded.
        // Values: peak 10 at (3, 3), the other 8 cells of the square 5, elsewhere 1 in even
        // columns and 3 in odd ones.
        let mut m = vec![0.0f32; 64];
        for r in 0..8 {
            for c in 0..8 {
                m[r * 8 + c] = if c % 2 == 0 { 1.0 } else { 3.0 };
            }
        }
        for r in 2..=4 {
            for c in 2..=4 {
                m[r * 8 + c] = 5.0;
            }
        }
        m[3 * 8 + 3] = 10.0;
        // Sidelobe: 64 − 9 = 55 cells. Columns 2 and 4 (even, value 1) lose 3 cells each,
        // column 3 (odd, 3) loses 3: even cells 32 − 6 = 26 of 1, odd 32 − 3 = 29 of 3.
        let mean = (26.0 * 1.0 + 29.0 * 3.0) / 55.0;
        let var = (26.0 * 1.0 + 29.0 * 9.0) / 55.0 - mean * mean;
        let psr = (10.0 - mean) / f64::sqrt(var);
        // APCE: min 1; (F − min)² over all 64 cells: 26 even cells 0, 29 odd cells 4, the eight
        // fives 16 each, the peak 81; range² = 81.
        let energy = 29.0 * 4.0 + 8.0 * 16.0 + 81.0;
        let apce = 81.0 / (energy / 64.0);
        let s = ResponseStats::of_map(&m, 8, (3, 3));
        assert!((s.psr as f64 - psr).abs() < 1e-5, "{} vs {psr}", s.psr);
        assert!((s.apce as f64 - apce).abs() < 1e-4, "{} vs {apce}", s.apce);
    }

    #[test]
    fn degenerate_maps_give_zeros() {
        assert_eq!(
            ResponseStats::of_map(&[], 0, (0, 0)),
            ResponseStats::default()
        );
        assert_eq!(
            ResponseStats::of_map(&[1.0; 3], 2, (0, 0)),
            ResponseStats::default()
        );
        let flat = ResponseStats::of_map(&[2.0; 9], 3, (1, 1));
        assert_eq!((flat.peak, flat.psr, flat.apce), (2.0, 0.0, 0.0));
    }

    #[test]
    fn states_from_the_thresholds() {
        let of = |c| TrackState::of_confidence(c, 0.22, 0.30);
        assert_eq!(of(0.0), TrackState::Lost);
        assert_eq!(of(0.2199), TrackState::Lost);
        assert_eq!(of(0.22), TrackState::Uncertain);
        assert_eq!(of(0.2999), TrackState::Uncertain);
        assert_eq!(of(0.30), TrackState::Tracking);
        assert_eq!(of(1.0), TrackState::Tracking);
        // Equal thresholds leave no uncertain band.
        assert_eq!(
            TrackState::of_confidence(0.5, 0.5, 0.5),
            TrackState::Tracking
        );
        assert_eq!(TrackState::of_confidence(0.4, 0.5, 0.5), TrackState::Lost);
    }

    #[test]
    fn state_names() {
        assert_eq!(TrackState::Lost.to_string(), "lost");
        assert_eq!(TrackState::default(), TrackState::Tracking);
        assert_eq!(TrackState::Uncertain.as_str(), "uncertain");
    }
}
