//! What the tracker holds between frames, and its steps: initialisation, detection,
//! re-detection and training.

use crate::channel_weights::ChannelWeights;
use crate::colour::{ColourModel, ColourScratch};
use crate::context::suppression_window;
use crate::error::Result;
use crate::features::{FeatureExtractor, CHANNELS};
use crate::filter::{add_energy, crop_filter_response, CorrelationFilter};
use crate::fourier::{Fft2, C32};
use crate::geometry::{Areas, NormalisedSizes};
use crate::image::resize::Resizer;
use crate::image::subwindow::get_subwindow;
use crate::image::{Frame, ImageBuf};
use crate::labels::{gaussian_response, hann2d, view_label_params};
use crate::memory::Memory;
use crate::motion::MotionModel;
use crate::params::{Params, CONFIDENCE_PRIOR};
use crate::phash::{difference_score, hash_size, PerceptualHash};
use crate::redetect::Redetector;
use crate::reliability::{ResponseStats, TrackState};
use crate::scale::ScaleFilter;
use crate::support::ConstrainedFilter;

use super::{BBox, FrameInfo, Redetection, Track};

/// The resizers of the tracker's own resize stages (the feature extractor and the scale filter
/// hold theirs).
#[derive(Debug, Default)]
struct StageResizers {
    /// The search patch, `bg_area → norm_bg_area` (detection and training).
    search: Resizer,
    /// The colour search patch, `→ norm_pwp_search_area`.
    colour_search: Resizer,
    /// The context patch, `ct_area → norm_ct_area`.
    context: Resizer,
    /// The cropped correlation response, `→ norm_delta_area`.
    response: Resizer,
    /// The colour model's masks, `bg_area → norm_bg_area`.
    masks: Resizer,
}

/// Ridge term of the first frame's filter (the same as the tracker's λ1 default).
const LAMBDA_FIRST: f32 = 1e-3;

/// What the cues other than the tracker's model say about a window.
#[derive(Debug, Clone, Copy)]
pub(super) struct Evidence {
    /// Peak of the first frame's filter (channel weights uniform).
    pub(super) first_frame: f32,
    /// The colour response at the detection's peak.
    pub(super) colour: f32,
}

impl Evidence {
    /// Whether both cues reach `ratio` of their values in `usual` (the tracked frames').
    fn usual(&self, usual: &Evidence, ratio: f32) -> bool {
        self.first_frame >= ratio * usual.first_frame && self.colour >= ratio * usual.colour
    }
}

/// Where the tracker's window is: centre, scale and the areas that follow the scale.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pose {
    pub(super) pos: [f64; 2],
    pub(super) scale_factor: f64,
    pub(super) areas: Areas,
}

/// Everything a tracker holds between frames: the model, and every buffer, allocated at init.
pub(super) struct State {
    pub(super) image_hw: [usize; 2],
    /// `[cy, cx]`, 1-based (reference convention).
    pub(super) pos: [f64; 2],
    scale_factor: f64,
    base_target_sz: [usize; 2],
    pub(super) areas: Areas,
    sizes: NormalisedSizes,
    cf: [usize; 2],
    bins: usize,
    hann: Vec<f32>,
    ctx_window: Vec<f32>,
    yc: Vec<C32>,
    y0: Vec<C32>,
    fft: Fft2,
    features: FeatureExtractor,
    /// One resizer per resize stage, so that each keeps its coefficient tables (docs/algorithm.md
    /// §14.3).
    resizers: StageResizers,
    filter: CorrelationFilter,
    /// The filter constrained to the target's support ([`Params::support_iterations`]).
    support: Option<ConstrainedFilter>,
    weights: ChannelWeights,
    memory: Memory,
    hasher: PerceptualHash,
    hash: Vec<u8>,
    colour: ColourModel,
    colour_scratch: ColourScratch,
    scale: ScaleFilter,
    pub(super) motion: MotionModel,
    pub(super) redetector: Redetector,
    /// The running mean confidence of the tracked frames ([`Params::redetect_below`]).
    pub(super) mean_confidence: f32,
    /// The pose when the target was lost: the scale the search windows are taken at.
    pub(super) lost_pose: Pose,
    /// The running mean of the cues over the tracked frames, and its value at the loss.
    pub(super) mean_evidence: Option<Evidence>,
    pub(super) lost_evidence: Evidence,
    /// The filter of the first frame alone (with re-detection): the check of a jump.
    first_filter: Option<CorrelationFilter>,
    uniform_weights: Vec<f32>,
    /// The centres of the search windows of a lost frame (capacity `redetect_budget`).
    tiles: Vec<[f64; 2]>,
    /// The colour search patch.
    patch: ImageBuf<u8>,
    /// The context patch (its own buffer: sharing one with the smaller colour patch would
    /// refill the difference with zeros every frame).
    ctx_patch: ImageBuf<u8>,
    /// The search patch (detection and training sample, docs/algorithm.md §4.1 step 1 and
    /// §4.2 step 2).
    search: ImageBuf<u8>,
    /// `(pos, bg_area)` of the search patch whose spectrum `x_spec` holds: when training finds
    /// the same centre and area as the detection, the sample is the same bytes and is reused.
    search_key: Option<([f64; 2], [usize; 2])>,
    feat: Vec<f32>,
    x_spec: Vec<C32>,
    b_spec: Vec<C32>,
    den_extra: Vec<f32>,
    resp_spec: Vec<C32>,
    resp_plane: Vec<f32>,
    resp_crop: ImageBuf<f32>,
    resp_cf: ImageBuf<f32>,
    resp_pwp: Vec<f32>,
    /// The merged response `0.7·R_cf + 0.3·R_colour` (docs/algorithm.md §6.3), row-major
    /// `norm_delta_area²`.
    resp_merged: Vec<f32>,
    peaks: Vec<f32>,
    pub(super) last_box: BBox,
    pub(super) info: FrameInfo,
}

impl std::fmt::Debug for State {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("State")
            .field("pos", &self.pos)
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

impl State {
    /// Initialisation (docs/algorithm.md §3.1): geometry, windows, labels and the empty models.
    pub(super) fn new(p: &Params, frame: &Frame, bbox: &BBox) -> Result<Self> {
        let image_hw = [frame.height(), frame.width()];
        // Reference coordinates are 1-based: the centre of a 0-based box is shifted by one.
        let pos = [
            bbox.y + 1.0 + bbox.height / 2.0,
            bbox.x + 1.0 + bbox.width / 2.0,
        ];
        let target_sz = [bbox.height.round() as usize, bbox.width.round() as usize];
        let areas = Areas::with_padding(target_sz, image_hw, p.search_padding)?;
        let sizes = NormalisedSizes::new(&areas)?;
        let cf = sizes.cf_response_size;
        let mut fft = Fft2::new(cf);
        let bins = fft.spectrum_len();
        let mut resizer = Resizer::new();
        let spectrum = |fft: &mut Fft2, plane: &[f32]| {
            let mut s = vec![C32::default(); bins];
            fft.forward(plane, &mut s);
            s
        };
        let sigma = sizes.output_sigma(p.output_sigma_factor);
        let yc = spectrum(&mut fft, &gaussian_response(cf, sigma, 1.0));
        let y0 = spectrum(
            &mut fft,
            &gaussian_response(cf, p.gaussian_var_first * sigma, p.gaussian_peak_first),
        );
        let k = p.max_num_view;
        let view_labels: Vec<Vec<C32>> = (1..=k)
            .map(|i| {
                let (m, pk) = view_label_params(i, k, p.gaussian_var_view, p.gaussian_peak_view);
                spectrum(&mut fft, &gaussian_response(cf, m * sigma, pk))
            })
            .collect();
        let ctx_window = if p.use_context {
            suppression_window(sizes.ct_area, cf, &mut resizer)
        } else {
            Vec::new()
        };
        let nb = sizes.norm_bg_area;
        let s = hash_size(nb[1]).clamp(1, nb[0].min(nb[1]));
        let scale_model_sz = sizes.scale_model_sz(p.scale_model_max_area);
        let delta = sizes.norm_delta_area;
        let crop_n = sizes.response_crop();
        Ok(State {
            image_hw,
            pos,
            scale_factor: 1.0,
            base_target_sz: target_sz,
            areas,
            sizes,
            cf,
            bins,
            hann: hann2d(cf),
            ctx_window,
            yc,
            y0,
            fft,
            features: FeatureExtractor::new(),
            resizers: StageResizers::default(),
            filter: CorrelationFilter::new(CHANNELS, bins),
            support: (p.support_iterations > 0).then(|| {
                let mut s = ConstrainedFilter::new(CHANNELS, cf, bins);
                let cell = crate::geometry::CELL as f64;
                let t = [
                    sizes.norm_target_sz[0] as f64 / cell,
                    sizes.norm_target_sz[1] as f64 / cell,
                ];
                s.set_centred_box(t, p.support_margin);
                s
            }),
            weights: ChannelWeights::new(CHANNELS),
            memory: Memory::new(CHANNELS, bins, p.memory_numerator, p.lambda2, &view_labels),
            hasher: PerceptualHash::new(nb[0], nb[1], s),
            hash: Vec::new(),
            colour: ColourModel::new(),
            colour_scratch: ColourScratch::default(),
            scale: ScaleFilter::new(p, target_sz, scale_model_sz, areas.bg_area, image_hw),
            motion: MotionModel::new(p.motion_smoothing),
            redetector: Redetector::new(),
            mean_confidence: CONFIDENCE_PRIOR,
            lost_pose: Pose {
                pos,
                scale_factor: 1.0,
                areas,
            },
            mean_evidence: None,
            lost_evidence: Evidence {
                first_frame: 0.0,
                colour: 0.0,
            },
            first_filter: p.redetect.then(|| CorrelationFilter::new(CHANNELS, bins)),
            uniform_weights: vec![1.0 / CHANNELS as f32; CHANNELS],
            tiles: Vec::with_capacity(if p.redetect { p.redetect_budget } else { 0 }),
            patch: ImageBuf::default(),
            ctx_patch: ImageBuf::default(),
            search: ImageBuf::default(),
            search_key: None,
            feat: vec![0.0; CHANNELS * cf[0] * cf[1]],
            x_spec: vec![C32::default(); CHANNELS * bins],
            b_spec: vec![C32::default(); CHANNELS * bins],
            den_extra: vec![0.0; bins],
            resp_spec: vec![C32::default(); bins],
            resp_plane: vec![0.0; cf[0] * cf[1]],
            resp_crop: ImageBuf::new(crop_n, crop_n, 1),
            resp_cf: ImageBuf::new(delta, delta, 1),
            resp_pwp: Vec::new(),
            resp_merged: vec![0.0; delta * delta],
            peaks: vec![0.0; CHANNELS],
            last_box: BBox::new(0.0, 0.0, 0.0, 0.0),
            info: FrameInfo {
                scale_factor: 1.0,
                first_frame_score: f32::NAN,
                colour_score: f32::NAN,
                ..FrameInfo::default()
            },
        })
    }

    pub(super) fn pose(&self) -> Pose {
        Pose {
            pos: self.pos,
            scale_factor: self.scale_factor,
            areas: self.areas,
        }
    }

    pub(super) fn set_pose(&mut self, pose: Pose) {
        self.pos = pose.pos;
        self.scale_factor = pose.scale_factor;
        self.areas = pose.areas;
    }

    /// A lost frame (module `redetect`), after the frame's own detection `own`: the search
    /// windows of this frame's part of the region around the anchor, at the scale of the loss,
    /// each scored by the detection's merged response. The best candidate replaces the own
    /// detection when, re-detected at its centre ([`Params::redetect_refine`]), it scores at least
    /// [`Params::reacquire_above`] and higher than the own detection by
    /// [`Params::redetect_margin`], and the first frame's filter and the colour model agree
    /// ([`Params::redetect_verify`]). The tracker also recovers when its own detection reaches
    /// [`Params::redetect_below`] × the mean confidence at the loss with both cues usual.
    pub(super) fn redetect(
        &mut self,
        p: &Params,
        frame: &Frame,
        own: Track,
        own_evidence: Evidence,
    ) -> Track {
        let own_pose = self.pose();
        let usual = self.lost_evidence;
        let lost = self.lost_pose;
        self.scale_factor = lost.scale_factor;
        self.areas = lost.areas;
        let arf = self.areas.area_resize_factor;
        let range = self.sizes.norm_delta_area as f64 / arf;
        let step = [range * p.redetect_step, range * p.redetect_step];
        let [h, w] = self.image_hw;
        let a = self.redetector.anchor();
        let reach = |c: f64, side: usize, s: f64| ((c - 1.0).max(side as f64 - c) / s).ceil();
        let max_rings = reach(a[0], h, step[0])
            .max(reach(a[1], w, step[1]))
            .max(1.0) as usize;
        let rings = self.redetector.rings(p.redetect_growth, max_rings);
        // The level of a re-acquisition: the loss threshold at the loss.
        let level = self.redetector.level() * p.redetect_below;
        let mut tiles = std::mem::take(&mut self.tiles);
        self.redetector
            .scan(step, rings, p.redetect_budget, self.image_hw, &mut tiles);
        let mut best_v = f32::NEG_INFINITY;
        let mut best_pos = a;
        for &c in &tiles {
            self.pos = c;
            let (peak, v) = self.respond(p, frame);
            if v > best_v {
                let d = self.step_to(peak);
                best_v = v;
                best_pos = [c[0] + d[0], c[1] + d[1]];
            }
        }
        let windows = tiles.len();
        self.tiles = tiles;
        let mut found = Redetection {
            windows,
            centre: best_pos,
            score: best_v,
            first_frame_score: f32::NAN,
            colour_score: f32::NAN,
            accepted: false,
        };
        let mut track = own;
        self.set_pose(own_pose);
        if best_v.is_finite() {
            self.scale_factor = lost.scale_factor;
            self.areas = lost.areas;
            self.pos = best_pos;
            self.clamp_to_frame(p);
            // Two detections: the first centres the window on the candidate, the second scores
            // it there (a target near a window's edge is damped by the cosine window).
            let mut confirmed = self.detect(p, frame);
            for _ in 1..p.redetect_refine {
                self.areas = lost.areas;
                self.scale_factor = lost.scale_factor;
                let again = self.detect(p, frame);
                if again.confidence < confirmed.confidence {
                    break;
                }
                confirmed = again;
            }
            let evidence = self.evidence();
            // A jump needs the independent cues to agree: the first frame's filter and the
            // colour model must prefer the candidate too (distractor check).
            found.score = confirmed.confidence;
            found.first_frame_score = evidence.first_frame;
            found.colour_score = evidence.colour;
            if confirmed.confidence >= p.reacquire_above
                && confirmed.confidence > own.confidence * (1.0 + p.redetect_margin)
                && evidence.first_frame > own_evidence.first_frame
                && evidence.usual(&usual, p.redetect_verify)
            {
                track = confirmed;
                found.accepted = true;
            } else {
                self.set_pose(own_pose);
            }
        }
        self.info.redetection = Some(found);
        // The own detection recovers when it scores and looks like the tracked target again.
        if found.accepted
            || (track.confidence >= level && own_evidence.usual(&usual, p.redetect_verify))
        {
            self.redetector.recover();
            return track;
        }
        // Still lost. A detection at the loss threshold moves the anchor (a target that only
        // looks unusual is followed, without learning from it); a weaker one leaves the anchor
        // where the target was last trusted, moved on by its decaying velocity. The box reported
        // is the anchor's at the scale of the loss.
        if track.confidence >= level {
            self.redetector.move_anchor(self.pos);
        }
        self.set_pose(Pose {
            pos: self.redetector.anchor(),
            ..lost
        });
        let bbox = self.current_box(self.areas.target_sz);
        self.redetector.next_frame();
        let hi = [self.image_hw[0] as f64, self.image_hw[1] as f64];
        self.redetector.clamp_anchor([1.0, 1.0], hi);
        Track {
            bbox,
            state: TrackState::Lost,
            ..track
        }
    }

    /// The independent cues at the last detection's peak (after [`State::detect`]): the first
    /// frame's filter on its sample (the best value within one cell of the peak) and the colour
    /// response at the peak.
    pub(super) fn evidence(&mut self) -> Evidence {
        let delta = self.sizes.norm_delta_area;
        let (r, c) = self.info.peak.unwrap_or(((delta - 1) / 2, (delta - 1) / 2));
        let colour = self.resp_pwp.get(r * delta + c).copied().unwrap_or(0.0);
        let Some(first) = &self.first_filter else {
            return Evidence {
                first_frame: 0.0,
                colour,
            };
        };
        let uniform = &self.uniform_weights;
        first.response_spectrum(&self.x_spec, uniform, LAMBDA_FIRST, &mut self.resp_spec);
        self.fft.inverse(&self.resp_spec, &mut self.resp_plane);
        self.crop_response();
        // The crop's cells are stretched onto the `delta` grid (docs/algorithm.md §6.2): element
        // `i` of the grid samples cell `(i + 0.5)·n/delta − 0.5`.
        let n = self.resp_crop.width;
        let cell = |i: usize| ((i as f64 + 0.5) * n as f64 / delta as f64 - 0.5).round() as i64;
        let (cr, cc) = (cell(r), cell(c));
        let mut first_frame = f32::NEG_INFINITY;
        for i in (cr - 1).max(0)..=(cr + 1).min(n as i64 - 1) {
            for j in (cc - 1).max(0)..=(cc + 1).min(n as i64 - 1) {
                first_frame = first_frame.max(self.resp_crop.data[i as usize * n + j as usize]);
            }
        }
        Evidence {
            first_frame,
            colour,
        }
    }

    /// Keeps the centre in the 1-based `[1, H] × [1, W]` when [`Params::keep_centre_in_frame`]:
    /// without it a lost target can wander off the image.
    pub(super) fn clamp_to_frame(&mut self, p: &Params) {
        if p.keep_centre_in_frame {
            self.pos[0] = self.pos[0].clamp(1.0, self.image_hw[0] as f64);
            self.pos[1] = self.pos[1].clamp(1.0, self.image_hw[1] as f64);
        }
    }

    /// The box of the current position with size `target_sz`, 0-based.
    pub(super) fn current_box(&self, target_sz: [usize; 2]) -> BBox {
        let (h, w) = (target_sz[0] as f64, target_sz[1] as f64);
        BBox::new(
            self.pos[1] - w / 2.0 - 1.0,
            self.pos[0] - h / 2.0 - 1.0,
            w,
            h,
        )
    }

    /// Features of the context patch (`self.ctx_patch`, into `b_spec`) or of the search patch
    /// (`self.search`, into `x_spec`), multiplied by `window` and transformed (docs/algorithm.md
    /// §5, §3.2).
    fn spectrum_of_patch(&mut self, window: &[f32], out_is_context: bool) {
        let plane = self.cf[0] * self.cf[1];
        let (patch, out) = if out_is_context {
            (&self.ctx_patch, &mut self.b_spec)
        } else {
            (&self.search, &mut self.x_spec)
        };
        self.features.extract(patch, self.cf, &mut self.feat);
        for (f, o) in self
            .feat
            .chunks_exact_mut(plane)
            .zip(out.chunks_exact_mut(self.bins))
        {
            for (v, w) in f.iter_mut().zip(window) {
                *v *= w;
            }
            self.fft.forward(f, o);
        }
    }

    /// The search patch at the current centre and area and its spectrum `x_spec`, unless they
    /// are already those of this centre and area (training right after a detection that moved
    /// neither: same frame, same crop, same bytes).
    fn search_sample(&mut self, frame: &Frame) {
        let key = (self.pos, self.areas.bg_area);
        if self.search_key == Some(key) {
            return;
        }
        get_subwindow(
            frame,
            self.pos,
            self.sizes.norm_bg_area,
            self.areas.bg_area,
            &mut self.search,
            &mut self.resizers.search,
        );
        let hann = std::mem::take(&mut self.hann);
        self.spectrum_of_patch(&hann, false);
        self.hann = hann;
        self.search_key = Some(key);
    }

    /// The merged response `0.7·R_cf + 0.3·R_colour` (docs/algorithm.md §6.3, §8.2) of the search
    /// window centred on `self.pos` into `resp_merged`, and its first maximum in column-major
    /// order.
    fn respond(&mut self, p: &Params, frame: &Frame) -> ((usize, usize), f32) {
        let arf = self.areas.area_resize_factor;
        // Correlation response on the search patch (eq. 11); a new frame needs a new sample.
        self.search_key = None;
        self.search_sample(frame);
        // Without the channel-weight module the weights stay at their initial 1/D.
        match &self.support {
            Some(s) if s.is_solved() => {
                s.response_spectrum(&self.x_spec, self.weights.as_slice(), &mut self.resp_spec)
            }
            _ => self.filter.response_spectrum(
                &self.x_spec,
                self.weights.as_slice(),
                p.lambda1,
                &mut self.resp_spec,
            ),
        }
        self.fft.inverse(&self.resp_spec, &mut self.resp_plane);
        self.crop_response();
        self.resp_cf
            .reshape(self.sizes.norm_delta_area, self.sizes.norm_delta_area, 1);
        self.resizers
            .response
            .resize_f32_auto(&self.resp_crop, &mut self.resp_cf);
        let d = CHANNELS as f32;
        // Colour response on its own search patch (docs/algorithm.md §8.2).
        let npwp = self.sizes.norm_pwp_search_area;
        let pwp_area = [
            ((npwp[0] as f64 / arf).round() as usize).max(1),
            ((npwp[1] as f64 / arf).round() as usize).max(1),
        ];
        get_subwindow(
            frame,
            self.pos,
            npwp,
            pwp_area,
            &mut self.patch,
            &mut self.resizers.colour_search,
        );
        self.colour.response(
            &self.patch,
            self.sizes.norm_target_sz,
            &mut self.resp_pwp,
            &mut self.colour_scratch,
        );
        // Merge and take the first maximum in column-major order (docs/algorithm.md §6.3).
        let delta = self.sizes.norm_delta_area;
        let (wcf, wpwp) = ((1.0 - p.merge_factor as f64) as f32, p.merge_factor);
        let mut best = ((delta - 1) / 2, (delta - 1) / 2);
        let mut best_v = f32::NEG_INFINITY;
        for c in 0..delta {
            for r in 0..delta {
                let i = r * delta + c;
                let v = wcf * (self.resp_cf.data[i] * d)
                    + wpwp * self.resp_pwp.get(i).copied().unwrap_or(0.0);
                self.resp_merged[i] = v;
                if v > best_v {
                    best_v = v;
                    best = (r, c);
                }
            }
        }
        (best, best_v)
    }

    /// The displacement in image pixels `[dy, dx]` from the window's centre to the response
    /// element `peak` (docs/algorithm.md §6.3).
    fn step_to(&self, peak: (usize, usize)) -> [f64; 2] {
        let centre = (1.0 + self.sizes.norm_delta_area as f64) / 2.0;
        let arf = self.areas.area_resize_factor;
        [
            ((peak.0 + 1) as f64 - centre) / arf,
            ((peak.1 + 1) as f64 - centre) / arf,
        ]
    }

    /// Detection (docs/algorithm.md §4.1): translation, the output box, then the scale.
    pub(super) fn detect(&mut self, p: &Params, frame: &Frame) -> Track {
        let (best, best_v) = self.respond(p, frame);
        let delta = self.sizes.norm_delta_area;
        let step = self.step_to(best);
        if step[0].is_finite() && step[1].is_finite() {
            self.pos[0] += step[0];
            self.pos[1] += step[1];
            self.clamp_to_frame(p);
        }
        // The box carries the size from before the scale update (docs/algorithm.md §4.3).
        let lagged = self.current_box(self.areas.target_sz);
        // Scale (docs/algorithm.md §7.3) and the new areas (§2.3).
        let (index, _) = self.scale.detect(frame, self.pos, self.scale_factor);
        self.scale_factor = self.scale.apply(self.scale_factor, index);
        let t = [
            ((self.base_target_sz[0] as f64 * self.scale_factor).round() as usize).max(1),
            ((self.base_target_sz[1] as f64 * self.scale_factor).round() as usize).max(1),
        ];
        if let Ok(a) = Areas::with_padding(t, self.image_hw, p.search_padding) {
            self.areas = a;
        }
        self.info.peak = Some(best);
        self.info.peak_value = best_v;
        self.info.response = ResponseStats::of_map(&self.resp_merged, delta, best);
        self.info.scale_index = Some(index);
        self.info.scale_factor = self.scale_factor;
        let bbox = if p.report_updated_size {
            self.current_box(self.areas.target_sz)
        } else {
            lagged
        };
        let confidence = if best_v.is_finite() {
            best_v.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let state = TrackState::of_confidence(confidence, p.lost_below, p.uncertain_below);
        Track {
            bbox,
            confidence,
            state,
        }
    }

    /// `cropFilterResponse` (docs/algorithm.md §6.2) of the response plane into `resp_crop`.
    fn crop_response(&mut self) {
        crop_filter_response(&self.resp_plane, self.cf, &mut self.resp_crop);
    }

    /// Training (docs/algorithm.md §4.2) at the current position and scale; `confidence` is that of
    /// this frame's detection (`None` on the first frame).
    pub(super) fn train(&mut self, p: &Params, frame: &Frame, confidence: Option<f32>) {
        let first = confidence.is_none();
        let bins = self.bins;
        // Context term λ3·Σ_d |b̂_d|² (docs/algorithm.md §9.3).
        self.den_extra.iter_mut().for_each(|v| *v = 0.0);
        if p.use_context {
            get_subwindow(
                frame,
                self.pos,
                self.sizes.norm_ct_area,
                self.sizes.ct_area,
                &mut self.ctx_patch,
                &mut self.resizers.context,
            );
            let window = std::mem::take(&mut self.ctx_window);
            self.spectrum_of_patch(&window, true);
            self.ctx_window = window;
            add_energy(&self.b_spec, bins, &mut self.den_extra);
            self.den_extra.iter_mut().for_each(|v| *v *= p.lambda3);
        }
        // The training sample x̂ (docs/algorithm.md §4.2 step 2).
        self.search_sample(frame);
        // Memory: view selection by the pHash difference score (docs/algorithm.md §11).
        self.info.view_selected = false;
        if p.use_memory {
            self.hasher.hash(&self.search, &mut self.hash);
            if first {
                self.memory.init(&self.x_spec, &self.y0, &self.hash);
            }
            let score = difference_score(&self.hash, self.memory.last_hash());
            self.info.dif_score = score;
            let trusted = confidence.map_or(true, |c| c >= p.memory_min_confidence);
            if score > p.view_threshold && trusted {
                self.memory.select(&self.x_spec, &self.hash);
                self.info.view_selected = true;
            }
            for (d, m) in self
                .den_extra
                .iter_mut()
                .zip(self.memory.denominator_terms())
            {
                *d += m;
            }
            self.info.num_view = self.memory.len();
        }
        // Channel weights with the filter before this frame's update (eq. 10, docs/algorithm.md
        // §10).
        if !first && p.use_channel_weights {
            self.filter.channel_peaks(
                &self.x_spec,
                p.lambda1,
                &mut self.fft,
                &mut self.resp_spec,
                &mut self.resp_plane,
                &mut self.peaks,
            );
            self.weights.update(&self.peaks, p.weight_lr);
        }
        // The filter (eqs. 8-9).
        let extra_num = if p.use_memory {
            Some(self.memory.numerator_terms())
        } else {
            None
        };
        let rate = if first {
            None
        } else {
            Some(p.learning_rate_cf)
        };
        self.filter.learn(
            &self.x_spec,
            &self.yc,
            extra_num,
            Some(&self.den_extra),
            rate,
        );
        if first {
            if let Some(f) = &mut self.first_filter {
                f.learn(&self.x_spec, &self.y0, None, None, None);
            }
        }
        // Colour histograms (docs/algorithm.md §8.3) on the same patch.
        let colour_rate = if first {
            None
        } else {
            Some(p.learning_rate_pwp)
        };
        self.colour.learn(
            &self.search,
            self.areas.bg_area,
            self.areas.fg_area,
            self.areas.target_sz,
            colour_rate,
            &mut self.resizers.masks,
        );
        // The filter on its support (module `support`).
        if let Some(s) = &mut self.support {
            s.solve(
                self.filter.numerator(),
                self.filter.denominator(),
                p.lambda1,
                p.support_iterations,
                p.support_penalty,
                &mut self.fft,
            );
        }
        // Scale model (docs/algorithm.md §7.3), on this frame's detection samples when the scale
        // did not change.
        if first {
            self.scale.learn(frame, self.pos, self.scale_factor);
        } else {
            self.scale
                .learn_on_detected_frame(frame, self.pos, self.scale_factor);
        }
        self.info.pos = self.pos;
        self.info.gray_weight = self.weights.as_slice()[0];
    }
}
