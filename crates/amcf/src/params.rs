//! Every hyper-parameter of the tracker (docs/algorithm.md §12), the two presets and the switches
//! of the paper's Table I ablation.

use crate::error::{Error, Result};

/// How the memory views enter the numerator of the filter (docs/algorithm.md §9.4, §13.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum MemoryNumerator {
    /// The reference code: only the newest view, always with the label `Y_K`.
    #[default]
    NewestOnly,
    /// Paper eqs. (8)-(9): all views, slot `i` of `L` with label `Y_{K−L+i}`.
    AllGraded,
}

/// The parameter sets: the reference code's two and the project's `robust` one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Preset {
    /// `params.txt` as shipped (the reference default).
    #[default]
    Uavdt,
    /// The UAV123 learning rates from `params.txt`'s comments.
    Uav123,
    /// AMCF as the short-term core with what long-term and UAV trackers add: motion prediction,
    /// re-detection after a loss and distractor checks (docs/results.md measures each).
    Robust,
}

impl std::str::FromStr for Preset {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "uavdt" => Ok(Preset::Uavdt),
            "uav123" => Ok(Preset::Uav123),
            "robust" => Ok(Preset::Robust),
            _ => Err(Error::InvalidParams {
                name: "preset",
                reason: format!("unknown preset `{s}` (expected robust, uav123 or uavdt)"),
            }),
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Preset::Uavdt => "uavdt",
            Preset::Uav123 => "uav123",
            Preset::Robust => "robust",
        })
    }
}

/// The module combinations of the paper's Table I (CW = channel weights, CC = compressed
/// context, AM = augmented memory).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Variant {
    /// All modules (AMCF).
    #[default]
    Full,
    /// No channel weights, no context, no memory (the first-frame term is part of the memory).
    Baseline,
    /// Baseline + channel weights.
    BaselineCw,
    /// Baseline + compressed context + augmented memory.
    BaselineCcAm,
    /// Baseline + channel weights + compressed context.
    BaselineCwCc,
}

impl Variant {
    /// All variants in the order of Table I's rows, bottom to top.
    pub const ALL: [Variant; 5] = [
        Variant::Baseline,
        Variant::BaselineCw,
        Variant::BaselineCcAm,
        Variant::BaselineCwCc,
        Variant::Full,
    ];

    /// `(channel weights, compressed context, augmented memory)`.
    pub fn modules(self) -> (bool, bool, bool) {
        match self {
            Variant::Full => (true, true, true),
            Variant::Baseline => (false, false, false),
            Variant::BaselineCw => (true, false, false),
            Variant::BaselineCcAm => (false, true, true),
            Variant::BaselineCwCc => (true, true, false),
        }
    }
}

impl std::str::FromStr for Variant {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "full" => Ok(Variant::Full),
            "baseline" => Ok(Variant::Baseline),
            "baseline+cw" => Ok(Variant::BaselineCw),
            "baseline+cc+am" | "baseline+am+cc" => Ok(Variant::BaselineCcAm),
            "baseline+cw+cc" | "baseline+cc+cw" => Ok(Variant::BaselineCwCc),
            _ => Err(Error::InvalidParams {
                name: "variant",
                reason: format!(
                    "unknown variant `{s}` (expected full, baseline, baseline+cw, baseline+cc+am or baseline+cw+cc)"
                ),
            }),
        }
    }
}

impl std::str::FromStr for MemoryNumerator {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "newest_only" => Ok(MemoryNumerator::NewestOnly),
            "all_graded" => Ok(MemoryNumerator::AllGraded),
            _ => Err(Error::InvalidParams {
                name: "memory_numerator",
                reason: format!("unknown value `{s}` (expected newest_only or all_graded)"),
            }),
        }
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Variant::Full => "full",
            Variant::Baseline => "baseline",
            Variant::BaselineCw => "baseline+cw",
            Variant::BaselineCcAm => "baseline+cc+am",
            Variant::BaselineCwCc => "baseline+cw+cc",
        })
    }
}

/// Default of [`Params::lost_below`]: flags 72% of target-absent frames and 1.7% of correctly
/// tracked ones on the shared sequences (docs/reliability.md).
pub const LOST_BELOW: f32 = 0.22;
/// Default of [`Params::uncertain_below`].
pub const UNCERTAIN_BELOW: f32 = 0.30;
/// The running mean confidence of [`Params::redetect_below`] before the first tracked frame:
/// about the median of correctly tracked frames on the shared sequences (docs/reliability.md).
pub const CONFIDENCE_PRIOR: f32 = 0.35;

/// All hyper-parameters. `Params::default()` is the reference's shipped configuration (UAVDT).
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// γ, learning rate of the filter numerator and denominator (paper eq. 9).
    pub learning_rate_cf: f32,
    /// η, learning rate of the channel weights (paper eq. 10).
    pub weight_lr: f32,
    /// Learning rate of the colour histograms.
    pub learning_rate_pwp: f32,
    /// λ1, ridge term added once to the channel-summed denominator (paper eq. 8).
    pub lambda1: f32,
    /// λ2, weight of the first-frame and memory terms (paper eq. 8).
    pub lambda2: f32,
    /// λ3, weight of the compressed context (paper eq. 8).
    pub lambda3: f32,
    /// σ_c = sqrt(prod(norm_target_sz))·factor/cell of the current label.
    pub output_sigma_factor: f64,
    /// μ, σ multiplier per memory step (the paper calls it a variance; it scales σ, eq. 6).
    pub gaussian_var_view: f64,
    /// ν, peak multiplier per memory step (eq. 6).
    pub gaussian_peak_view: f64,
    /// φ-like σ multiplier of the first-frame label (eq. 7).
    pub gaussian_var_first: f64,
    /// Peak of the first-frame label (eq. 7).
    pub gaussian_peak_first: f64,
    /// K, the number of memory views.
    pub max_num_view: usize,
    /// τ, a view is selected when its pHash difference score exceeds it (strictly).
    pub view_threshold: f64,
    /// pHash block side S as a percentage of the normalised patch width (`filterSize`).
    pub hash_percent: f64,
    /// Weight of the colour response in the merged response.
    pub merge_factor: f32,
    /// Number of DSST scales.
    pub num_scales: usize,
    /// Ratio between neighbouring DSST scales.
    pub scale_step: f64,
    /// σ_s = sqrt(num_scales)·factor of the DSST label.
    pub scale_sigma_factor: f64,
    /// DSST learning rate.
    pub learning_rate_scale: f32,
    /// DSST ridge term.
    pub lambda_scale: f32,
    /// Cap on the DSST sample area in pixels (`scale_model_max_area`).
    pub scale_model_max_area: f64,
    /// Use the reliability weights of the channels (paper eq. 10); off: all 1/D.
    pub use_channel_weights: bool,
    /// Use the compressed context term (λ3).
    pub use_context: bool,
    /// Use the augmented memory: the first-frame term and the views.
    pub use_memory: bool,
    /// How the views enter the numerator.
    pub memory_numerator: MemoryNumerator,
    /// Report each frame's box with the size estimated in that frame. The reference reports the
    /// size from before the frame's scale update (a one-frame lag, docs/algorithm.md §4.3); `false`
    /// replicates it.
    pub report_updated_size: bool,
    /// Keep the target centre inside the frame. The reference does not, and once it has lost a
    /// target it can report boxes wholly outside the image (OTB Jogging-1 from frame 104); on
    /// tracked targets the two agree. `false` replicates the reference.
    pub keep_centre_in_frame: bool,
    /// [`Track::state`](crate::Track) is `Lost` when the confidence is below this (calibrated on
    /// the shared sequences, docs/reliability.md).
    pub lost_below: f32,
    /// [`Track::state`](crate::Track) is `Uncertain` when the confidence is below this (and not lost).
    pub uncertain_below: f32,
    /// Confidence-gated memory (the paper's future work): a frame's view may enter the memory
    /// only when the frame's confidence is at least this. 0 replicates the reference.
    pub memory_min_confidence: f32,
    /// Frames whose confidence is below this do not update the models (filter, channel weights,
    /// colour histograms, scale filter). 0 replicates the reference.
    pub update_min_confidence: f32,
    /// The search area is the target padded by this multiple of its mean side on each axis
    /// (`bg = t + padding·(h + w)/2`, docs/algorithm.md §2.1, §15.3): a larger window reaches
    /// faster targets but holds more background. 1 replicates the reference.
    pub search_padding: f64,
    /// Motion prediction: the weight of the newest displacement in the smoothed velocity that
    /// moves each frame's search centre ahead of the target (module `motion`). 0 switches it off
    /// (the reference searches around the previous centre).
    pub motion_smoothing: f64,
    /// The predicted step is capped at this fraction of the search area on each axis.
    pub motion_max_step: f64,
    /// Re-detection (module `redetect`): a frame whose confidence falls below
    /// [`Params::redetect_below`] times the running mean confidence makes the tracker lost; it
    /// then stops learning and searches a growing region around where the target was last
    /// trusted. A candidate replaces the tracker's own detection when it scores higher by
    /// [`Params::redetect_margin`], at least [`Params::reacquire_above`], and the first frame's
    /// filter and the colour model agree. Off in the reference presets.
    pub redetect: bool,
    /// A tracked frame is a loss when its confidence is below this fraction of the running mean
    /// confidence of the tracked frames before it (confidence levels differ from one target to
    /// another: 0.25 to 0.42 on the shared sequences, docs/results.md); a lost tracker recovers
    /// when its own detection reaches this fraction of the mean at the loss with the first
    /// frame's filter and the colour model at [`Params::redetect_verify`] of their usual values,
    /// or when a candidate is re-acquired.
    pub redetect_below: f32,
    /// The lowest score at which a re-detection candidate can be re-acquired (absolute, as the
    /// confidence).
    pub reacquire_above: f32,
    /// While lost, a re-detection candidate replaces the frame's own detection only when its score
    /// exceeds the own detection's confidence by this fraction (no jump to a look-alike without
    /// evidence).
    pub redetect_margin: f32,
    /// Detections centred on the best candidate of a lost frame, each on the previous one's peak
    /// (1: one; more let a candidate found near a window's edge be scored at the centre).
    pub redetect_refine: usize,
    /// A jump also needs the first frame's filter and the colour model at the candidate to reach
    /// this fraction of their running means over the tracked frames before the loss.
    pub redetect_verify: f32,
    /// Weight of the newest tracked frame in the running mean confidence (it starts at
    /// [`CONFIDENCE_PRIOR`]).
    pub confidence_mean_rate: f32,
    /// The search region's rings (tiles around the anchor) grow by this many per frame lost.
    pub redetect_growth: f64,
    /// Search windows probed per lost frame, the anchor's included (the cost of a lost frame is
    /// about this many detections).
    pub redetect_budget: usize,
    /// Distance between neighbouring search windows, as a fraction of the detection range
    /// (`norm_delta_area` in image pixels).
    pub redetect_step: f64,
    /// The filter's support kept to the target (module `support`): this many ADMM iterations a
    /// frame solve the filter under the constraint that it is zero outside the target's cells, so
    /// that it learns the target rather than its surroundings and scores a target far from the
    /// window's centre fully (CSRT, BACF). 0 switches it off (the reference's closed-form filter).
    pub support_iterations: usize,
    /// The first ADMM penalty as a multiple of the mean filter denominator.
    pub support_penalty: f32,
    /// The support is the target's box grown by this many cells on each side.
    pub support_margin: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params::preset(Preset::Uavdt)
    }
}

impl Params {
    /// The parameters of a preset (docs/algorithm.md §12.2; only γ, η and the colour rate differ
    /// between the reference's two, which have every mechanism beyond the paper off).
    pub fn preset(preset: Preset) -> Self {
        match preset {
            Preset::Uavdt => Params::reference(0.023, 0.026, 0.023),
            Preset::Uav123 => Params::reference(0.00801, 0.009, 0.0225),
            Preset::Robust => Params {
                report_updated_size: true,
                search_padding: 1.5,
                motion_smoothing: 0.5,
                motion_max_step: 0.5,
                redetect: true,
                ..Params::reference(0.023, 0.026, 0.023)
            },
        }
    }

    /// The reference's parameters with its three learning rates γ, η and the colour rate.
    fn reference(gamma: f32, eta: f32, pwp: f32) -> Self {
        Params {
            learning_rate_cf: gamma,
            weight_lr: eta,
            learning_rate_pwp: pwp,
            lambda1: 1e-3,
            lambda2: 0.05,
            lambda3: 0.2,
            output_sigma_factor: 0.035,
            gaussian_var_view: 1.16,
            gaussian_peak_view: 0.75,
            gaussian_var_first: 1.28,
            gaussian_peak_first: 0.75,
            max_num_view: 5,
            view_threshold: 0.5,
            hash_percent: 25.0,
            merge_factor: 0.3,
            num_scales: 51,
            scale_step: 1.0218,
            scale_sigma_factor: 0.65,
            learning_rate_scale: 0.02512,
            lambda_scale: 1e-3,
            scale_model_max_area: 32.0 * 16.0,
            use_channel_weights: true,
            use_context: true,
            use_memory: true,
            memory_numerator: MemoryNumerator::NewestOnly,
            report_updated_size: false,
            keep_centre_in_frame: true,
            lost_below: LOST_BELOW,
            uncertain_below: UNCERTAIN_BELOW,
            memory_min_confidence: 0.0,
            update_min_confidence: 0.0,
            search_padding: 1.0,
            motion_smoothing: 0.0,
            motion_max_step: 0.5,
            redetect: false,
            redetect_below: 0.65,
            reacquire_above: 0.15,
            redetect_margin: 0.1,
            redetect_verify: 0.35,
            redetect_refine: 2,
            confidence_mean_rate: 0.1,
            redetect_growth: 0.5,
            redetect_budget: 9,
            redetect_step: 0.5,
            support_iterations: 0,
            support_penalty: 1.0,
            support_margin: 1.0,
        }
    }

    /// These parameters with the modules of a Table I variant switched on or off.
    pub fn with_variant(mut self, variant: Variant) -> Self {
        let (cw, cc, am) = variant.modules();
        self.use_channel_weights = cw;
        self.use_context = cc;
        self.use_memory = am;
        self
    }

    /// Sets the field `name` (its Rust name, e.g. `motion_smoothing`) from text, as the command
    /// line's `--set name=value` does. The value is not range-checked here: [`Params::validate`]
    /// (which [`Tracker::new`](crate::Tracker::new) calls) does that.
    pub fn set(&mut self, name: &str, value: &str) -> Result<()> {
        macro_rules! fields {
            ($($field:ident),* $(,)?) => {
                match name {
                    $(stringify!($field) => {
                        self.$field = value.trim().parse().map_err(|_| Error::InvalidParams {
                            name: stringify!($field),
                            reason: format!("`{value}` is not a valid value"),
                        })?;
                    })*
                    _ => {
                        return Err(Error::InvalidParams {
                            name: "set",
                            reason: format!(
                                "unknown parameter `{name}` (one of: {})",
                                [$(stringify!($field)),*].join(", ")
                            ),
                        })
                    }
                }
            };
        }
        fields!(
            learning_rate_cf,
            weight_lr,
            learning_rate_pwp,
            lambda1,
            lambda2,
            lambda3,
            output_sigma_factor,
            gaussian_var_view,
            gaussian_peak_view,
            gaussian_var_first,
            gaussian_peak_first,
            max_num_view,
            view_threshold,
            hash_percent,
            merge_factor,
            num_scales,
            scale_step,
            scale_sigma_factor,
            learning_rate_scale,
            lambda_scale,
            scale_model_max_area,
            use_channel_weights,
            use_context,
            use_memory,
            memory_numerator,
            report_updated_size,
            keep_centre_in_frame,
            lost_below,
            uncertain_below,
            memory_min_confidence,
            update_min_confidence,
            search_padding,
            motion_smoothing,
            motion_max_step,
            redetect,
            redetect_below,
            reacquire_above,
            confidence_mean_rate,
            redetect_margin,
            redetect_verify,
            redetect_refine,
            redetect_growth,
            redetect_budget,
            redetect_step,
            support_iterations,
            support_penalty,
            support_margin,
        );
        Ok(())
    }

    /// Checks every value's range.
    pub fn validate(&self) -> Result<()> {
        fn bad(name: &'static str, reason: &str) -> Result<()> {
            Err(Error::InvalidParams {
                name,
                reason: reason.to_string(),
            })
        }
        let unit = |v: f32| v.is_finite() && (0.0..=1.0).contains(&v);
        if !unit(self.learning_rate_cf) {
            return bad("learning_rate_cf", "must lie in [0, 1]");
        }
        if !unit(self.weight_lr) {
            return bad("weight_lr", "must lie in [0, 1]");
        }
        if !unit(self.learning_rate_pwp) {
            return bad("learning_rate_pwp", "must lie in [0, 1]");
        }
        if !unit(self.learning_rate_scale) {
            return bad("learning_rate_scale", "must lie in [0, 1]");
        }
        if !unit(self.merge_factor) {
            return bad("merge_factor", "must lie in [0, 1]");
        }
        for (name, v) in [
            ("lost_below", self.lost_below),
            ("uncertain_below", self.uncertain_below),
            ("memory_min_confidence", self.memory_min_confidence),
            ("update_min_confidence", self.update_min_confidence),
        ] {
            if !unit(v) {
                return bad(name, "must lie in [0, 1]");
            }
        }
        if self.lost_below > self.uncertain_below {
            return bad("lost_below", "must not exceed uncertain_below");
        }
        for (name, v) in [
            ("lambda1", self.lambda1),
            ("lambda2", self.lambda2),
            ("lambda3", self.lambda3),
            ("lambda_scale", self.lambda_scale),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, "must be finite and >= 0");
            }
        }
        if self.lambda1 <= 0.0 {
            return bad(
                "lambda1",
                "must be > 0 (it keeps the filter division defined)",
            );
        }
        for (name, v) in [
            ("output_sigma_factor", self.output_sigma_factor),
            ("gaussian_var_view", self.gaussian_var_view),
            ("gaussian_peak_view", self.gaussian_peak_view),
            ("gaussian_var_first", self.gaussian_var_first),
            ("gaussian_peak_first", self.gaussian_peak_first),
            ("scale_sigma_factor", self.scale_sigma_factor),
            ("scale_model_max_area", self.scale_model_max_area),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, "must be finite and > 0");
            }
        }
        if !(1..=64).contains(&self.max_num_view) {
            return bad("max_num_view", "must lie in 1..=64");
        }
        if !(self.view_threshold.is_finite() && (0.0..=1.0).contains(&self.view_threshold)) {
            return bad("view_threshold", "must lie in [0, 1]");
        }
        if !(self.hash_percent.is_finite() && self.hash_percent > 0.0 && self.hash_percent <= 100.0)
        {
            return bad("hash_percent", "must lie in (0, 100]");
        }
        if self.num_scales < 1 || self.num_scales > 255 {
            return bad("num_scales", "must lie in 1..=255");
        }
        if !(self.scale_step.is_finite() && self.scale_step > 1.0) {
            return bad("scale_step", "must be finite and > 1");
        }
        if !(self.search_padding.is_finite() && (0.5..=4.0).contains(&self.search_padding)) {
            return bad("search_padding", "must lie in [0.5, 4]");
        }
        if !(self.motion_smoothing.is_finite() && (0.0..=1.0).contains(&self.motion_smoothing)) {
            return bad("motion_smoothing", "must lie in [0, 1]");
        }
        if !(self.motion_max_step.is_finite() && (0.0..=1.0).contains(&self.motion_max_step)) {
            return bad("motion_max_step", "must lie in [0, 1]");
        }
        for (name, v) in [
            ("redetect_below", self.redetect_below),
            ("redetect_verify", self.redetect_verify),
            ("confidence_mean_rate", self.confidence_mean_rate),
        ] {
            if !unit(v) {
                return bad(name, "must lie in [0, 1]");
            }
        }
        if !(self.redetect_margin.is_finite() && (0.0..=4.0).contains(&self.redetect_margin)) {
            return bad("redetect_margin", "must lie in [0, 4]");
        }
        if !unit(self.reacquire_above) {
            return bad("reacquire_above", "must lie in [0, 1]");
        }
        if !(self.redetect_growth.is_finite() && (0.0..=100.0).contains(&self.redetect_growth)) {
            return bad("redetect_growth", "must lie in [0, 100]");
        }
        if !(1..=8).contains(&self.redetect_refine) {
            return bad("redetect_refine", "must lie in 1..=8");
        }
        if !(1..=1024).contains(&self.redetect_budget) {
            return bad("redetect_budget", "must lie in 1..=1024");
        }
        if self.support_iterations > 50 {
            return bad("support_iterations", "must be at most 50");
        }
        if !(self.support_penalty.is_finite() && self.support_penalty > 0.0) {
            return bad("support_penalty", "must be finite and > 0");
        }
        if !(self.support_margin.is_finite() && (0.0..=100.0).contains(&self.support_margin)) {
            return bad("support_margin", "must lie in [0, 100]");
        }
        if !(self.redetect_step.is_finite() && (0.05..=2.0).contains(&self.redetect_step)) {
            return bad("redetect_step", "must lie in [0.05, 2]");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_differ_only_in_the_three_learning_rates() {
        let a = Params::preset(Preset::Uavdt);
        let b = Params::preset(Preset::Uav123);
        assert_eq!(
            (a.learning_rate_cf, a.weight_lr, a.learning_rate_pwp),
            (0.023, 0.026, 0.023)
        );
        assert_eq!(
            (b.learning_rate_cf, b.weight_lr, b.learning_rate_pwp),
            (0.00801, 0.009, 0.0225)
        );
        let b2 = Params {
            learning_rate_cf: 0.023,
            weight_lr: 0.026,
            learning_rate_pwp: 0.023,
            ..b
        };
        assert_eq!(a, b2);
        assert_eq!(Params::default(), a);
        a.validate().unwrap();
        b.validate().unwrap();
    }

    #[test]
    fn every_field_can_be_set_by_name() {
        // The field names from the Debug form, so that a new field cannot be left out of `set`.
        let p = Params::preset(Preset::Robust);
        let text = format!("{p:#?}");
        let names: Vec<&str> = text
            .lines()
            .filter_map(|l| l.trim().split_once(": ").map(|(n, _)| n))
            .collect();
        assert!(names.len() > 40, "{names:?}");
        for name in names {
            let mut q = p.clone();
            // Every value's own Debug text parses back (bools, numbers, enum names in snake case).
            let value = text
                .lines()
                .find_map(|l| l.trim().strip_prefix(&format!("{name}: ")))
                .unwrap()
                .trim_end_matches(',');
            let value = match value {
                "NewestOnly" => "newest_only",
                "AllGraded" => "all_graded",
                v => v,
            };
            q.set(name, value).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(q, p, "{name}");
        }
        let mut q = p.clone();
        q.set("motion_smoothing", "0.25").unwrap();
        assert_eq!(q.motion_smoothing, 0.25);
        assert!(q.set("no_such_field", "1").is_err());
        assert!(q.set("redetect", "maybe").is_err());
    }

    #[test]
    fn names_round_trip_and_bad_values_are_rejected() {
        for v in Variant::ALL {
            assert_eq!(v.to_string().parse::<Variant>().unwrap(), v);
        }
        assert_eq!("UAV123".parse::<Preset>().unwrap(), Preset::Uav123);
        assert!("foo".parse::<Preset>().is_err());
        let p = Params {
            learning_rate_cf: f32::NAN,
            ..Params::default()
        };
        assert!(matches!(
            p.validate(),
            Err(Error::InvalidParams {
                name: "learning_rate_cf",
                ..
            })
        ));
        let p = Params {
            max_num_view: 0,
            ..Params::default()
        };
        assert!(p.validate().is_err());
        assert!(!Params::default().with_variant(Variant::Baseline).use_memory);
    }
}
