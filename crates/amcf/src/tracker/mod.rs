//! The tracker: initialisation and the per-frame loop in the reference's order (docs/algorithm.md
//! §3, §4). Each step calls the module that implements its concept.
//!
//! This file holds the public types and the per-frame loop; `state.rs` holds what the tracker
//! keeps between frames and its steps.

mod state;

use crate::error::{Error, Result};
use crate::image::Frame;
use crate::params::Params;
use crate::reliability::{ResponseStats, TrackState};
use state::{Evidence, Pose, State};

/// Frames smaller than this on either side are rejected.
pub const MIN_FRAME_SIDE: usize = 8;

/// An axis-aligned box in pixels: `(x, y)` is the top-left corner, **0-based** (OpenCV's
/// convention: the top-left pixel of the image is at `(0, 0)` and covers `[0, 1)²`).
///
/// Benchmark files use the 1-based OTB convention; see [`BBox::from_one_based`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BBox {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub width: f64,
    /// Height.
    pub height: f64,
}

impl BBox {
    /// A box from its top-left corner (0-based) and size.
    pub fn new(x: f64, y: f64, width: f64, height: f64) -> Self {
        BBox {
            x,
            y,
            width,
            height,
        }
    }

    /// A box given in the 1-based OTB/MATLAB convention of benchmark files.
    pub fn from_one_based(x: f64, y: f64, width: f64, height: f64) -> Self {
        BBox {
            x: x - 1.0,
            y: y - 1.0,
            width,
            height,
        }
    }

    /// `[x, y, w, h]` in the 1-based OTB/MATLAB convention.
    pub fn to_one_based(&self) -> [f64; 4] {
        [self.x + 1.0, self.y + 1.0, self.width, self.height]
    }

    /// Centre `(x + w/2, y + h/2)`.
    pub fn centre(&self) -> (f64, f64) {
        (self.x + self.width / 2.0, self.y + self.height / 2.0)
    }

    fn is_finite(&self) -> bool {
        self.x.is_finite()
            && self.y.is_finite()
            && self.width.is_finite()
            && self.height.is_finite()
    }
}

/// The result of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// The estimated box (0-based, see [`BBox`]).
    pub bbox: BBox,
    /// How sure the tracker is, in `[0, 1]`: the peak of the merged response
    /// `0.7·R_cf + 0.3·R_colour` clamped to `[0, 1]`. A perfect match of the learnt template
    /// and colour model gives about 1; on the shared sequences correctly tracked frames have a
    /// median of 0.40 and frames without the target 0.20 (docs/reliability.md).
    pub confidence: f32,
    /// The tracker's verdict on this box, from `confidence` and the thresholds
    /// [`Params::lost_below`] and [`Params::uncertain_below`].
    pub state: TrackState,
}

/// Internals of the last processed frame, as the reference's traces record them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameInfo {
    /// 1-based index of the frame since `init`.
    pub frame: usize,
    /// Target centre `[cy, cx]` in the reference's 1-based coordinates.
    pub pos: [f64; 2],
    /// 0-based `(row, col)` of the merged response's peak (detection frames only).
    pub peak: Option<(usize, usize)>,
    /// Value of the merged response at its peak.
    pub peak_value: f32,
    /// 0-based index of the chosen scale (the middle one means no change).
    pub scale_index: Option<usize>,
    /// The current scale factor.
    pub scale_factor: f64,
    /// pHash difference score against the last selected view (eq. 5); NaN on a frame that did
    /// not train (below [`Params::update_min_confidence`]).
    pub dif_score: f64,
    /// Whether this frame's view entered the memory.
    pub view_selected: bool,
    /// Views held in the memory.
    pub num_view: usize,
    /// Weight of the gray channel.
    pub gray_weight: f32,
    /// Sharpness of the merged response (detection frames only).
    pub response: ResponseStats,
    /// With re-detection: the first frame's filter at this frame's detection peak (the check of
    /// a jump; NaN otherwise).
    pub first_frame_score: f32,
    /// With re-detection: the colour response at this frame's detection peak (NaN otherwise).
    pub colour_score: f32,
    /// On a lost frame: the search windows probed and the best candidate, its centre
    /// `[cy, cx]` (1-based) and its score (module `redetect`).
    pub redetection: Option<Redetection>,
}

/// What the re-detection of one lost frame found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Redetection {
    /// Search windows probed.
    pub windows: usize,
    /// The best candidate's centre `[cy, cx]`, 1-based.
    pub centre: [f64; 2],
    /// Its score (the merged response's peak, as the confidence).
    pub score: f32,
    /// The first frame's filter at the candidate (NaN if not verified).
    pub first_frame_score: f32,
    /// The colour response at the candidate (NaN if not verified).
    pub colour_score: f32,
    /// Whether it was re-acquired.
    pub accepted: bool,
}

/// The AMCF tracker. Create it once, [`init`](Tracker::init) it on the first frame with a box,
/// then call [`update`](Tracker::update) on every following frame.
///
/// ```
/// use amcf::{BBox, Frame, Params, Tracker};
/// // A 64x64 gray frame with a bright square, which then moves 2 pixels right.
/// let mut img = vec![40u8; 64 * 64];
/// let paint = |img: &mut Vec<u8>, x0: usize| {
///     img.iter_mut().for_each(|p| *p = 40);
///     for y in 24..40 { for x in x0..x0 + 16 { img[y * 64 + x] = 220; } }
/// };
/// paint(&mut img, 24);
/// let mut tracker = Tracker::new(Params::default())?;
/// tracker.init(&Frame::gray(&img, 64, 64)?, BBox::new(24.0, 24.0, 16.0, 16.0))?;
/// paint(&mut img, 26);
/// let track = tracker.update(&Frame::gray(&img, 64, 64)?)?;
/// assert!((track.bbox.x - 26.0).abs() <= 2.0);
/// # Ok::<(), amcf::Error>(())
/// ```
#[derive(Debug)]
pub struct Tracker {
    params: Params,
    state: Option<Box<State>>,
}

impl Tracker {
    /// A tracker with validated parameters; it tracks nothing until `init`.
    pub fn new(params: Params) -> Result<Self> {
        params.validate()?;
        Ok(Tracker {
            params,
            state: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Whether `init` has succeeded.
    pub fn is_initialised(&self) -> bool {
        self.state.is_some()
    }

    /// Internals of the last frame, for debugging and traces.
    pub fn frame_info(&self) -> Option<&FrameInfo> {
        self.state.as_ref().map(|s| &s.info)
    }

    /// The current box estimate.
    pub fn bbox(&self) -> Option<BBox> {
        self.state.as_ref().map(|s| s.last_box)
    }

    /// Starts tracking the object in `bbox` on `frame` (frame 1 of the reference's loop). Calling
    /// it again restarts from scratch.
    pub fn init(&mut self, frame: &Frame, bbox: BBox) -> Result<()> {
        self.state = None;
        check_frame(frame)?;
        check_box(frame, &bbox)?;
        let mut state = Box::new(State::new(&self.params, frame, &bbox)?);
        state.train(&self.params, frame, None);
        state.last_box = state.current_box(state.areas.target_sz);
        state.info.frame = 1;
        self.state = Some(state);
        Ok(())
    }

    /// Tracks the object into the next frame.
    pub fn update(&mut self, frame: &Frame) -> Result<Track> {
        let state = self.state.as_mut().ok_or(Error::NotInitialised)?;
        check_same_size(state.image_hw, frame)?;
        let p = &self.params;
        state.info.redetection = None;
        let before = state.pose();
        let lost_before = state.redetector.is_lost();
        if lost_before {
            // While lost the window waits at the anchor, at the scale of the loss.
            state.set_pose(Pose {
                pos: state.redetector.anchor(),
                ..state.lost_pose
            });
        } else if state.motion.is_enabled() {
            let bg = state.areas.bg_area;
            let limit = [
                bg[0] as f64 * p.motion_max_step,
                bg[1] as f64 * p.motion_max_step,
            ];
            state.pos = state.motion.predict(state.pos, limit);
            state.clamp_to_frame(p);
        }
        let mut track = state.detect(p, frame);
        let mut evidence = None;
        if p.redetect {
            let own = state.evidence();
            state.info.first_frame_score = own.first_frame;
            state.info.colour_score = own.colour;
            evidence = Some(own);
            if !lost_before && track.confidence < p.redetect_below * state.mean_confidence {
                // A loss: the search starts where the target was last trusted.
                let v = state.motion.velocity();
                state.redetector.lose(before.pos, v, state.mean_confidence);
                state.lost_pose = before;
                state.lost_evidence = state.mean_evidence.unwrap_or(own);
                state.motion.reset();
            }
            if state.redetector.is_lost() {
                track = state.redetect(p, frame, track, own);
                evidence = None;
            }
        }
        if !state.redetector.is_lost() {
            if track.state != TrackState::Lost && !lost_before {
                let step = [state.pos[0] - before.pos[0], state.pos[1] - before.pos[1]];
                state.motion.observe(step);
            }
            let r = p.confidence_mean_rate;
            state.mean_confidence = (1.0 - r) * state.mean_confidence + r * track.confidence;
            if let Some(e) = evidence {
                state.mean_evidence = Some(match state.mean_evidence {
                    Some(m) => Evidence {
                        first_frame: (1.0 - r) * m.first_frame + r * e.first_frame,
                        colour: (1.0 - r) * m.colour + r * e.colour,
                    },
                    None => e,
                });
            }
        }
        if state.redetector.is_lost() {
            // Nothing is learnt while the target is lost: the window holds background.
            state.info.view_selected = false;
            state.info.dif_score = f64::NAN;
            state.info.pos = state.pos;
        } else if track.confidence >= p.update_min_confidence {
            state.train(p, frame, Some(track.confidence));
        } else {
            // No model update on a frame the tracker does not trust (LMCF-style gating).
            state.info.view_selected = false;
            state.info.dif_score = f64::NAN;
            state.info.pos = state.pos;
        }
        state.info.frame += 1;
        state.last_box = track.bbox;
        Ok(track)
    }
}

/// A frame of the `[height, width]` the tracker was initialised on.
pub(crate) fn check_same_size([h, w]: [usize; 2], frame: &Frame) -> Result<()> {
    if frame.width() != w || frame.height() != h {
        return Err(Error::FrameSizeChanged {
            expected_width: w,
            expected_height: h,
            width: frame.width(),
            height: frame.height(),
        });
    }
    Ok(())
}

fn check_frame(frame: &Frame) -> Result<()> {
    if frame.width() < MIN_FRAME_SIDE || frame.height() < MIN_FRAME_SIDE {
        return Err(Error::FrameTooSmall {
            width: frame.width(),
            height: frame.height(),
            min: MIN_FRAME_SIDE,
        });
    }
    Ok(())
}

fn check_box(frame: &Frame, b: &BBox) -> Result<()> {
    if !b.is_finite() {
        return Err(Error::InvalidBox(format!("{b:?} has a non-finite value")));
    }
    if b.width.round() < 1.0 || b.height.round() < 1.0 {
        return Err(Error::InvalidBox(format!(
            "{}x{} is smaller than one pixel (width and height must round to at least 1)",
            b.width, b.height
        )));
    }
    let (fw, fh) = (frame.width() as f64, frame.height() as f64);
    if b.width > 2.0 * fw || b.height > 2.0 * fh {
        return Err(Error::InvalidBox(format!(
            "{}x{} is more than twice the {}x{} frame",
            b.width, b.height, fw, fh
        )));
    }
    if b.x >= fw || b.y >= fh || b.x + b.width <= 0.0 || b.y + b.height <= 0.0 {
        return Err(Error::InvalidBox(format!(
            "box at ({}, {}) of {}x{} lies wholly outside the {}x{} frame",
            b.x, b.y, b.width, b.height, fw, fh
        )));
    }
    let (cx, cy) = b.centre();
    if cx < 0.0 || cy < 0.0 || cx > fw || cy > fh {
        return Err(Error::InvalidBox(format!(
            "the centre ({cx}, {cy}) of the box lies outside the {fw}x{fh} frame; a box may extend past the border, but its centre must be inside"
        )));
    }
    Ok(())
}
