//! Many targets in one video (beyond the paper).
//!
//! A [`MultiTracker`] holds one independent [`Tracker`] per target. Every target sees the same
//! borrowed [`Frame`], so a frame is decoded and converted once for all of them, and the targets
//! are updated in parallel on a rayon thread pool. The targets share nothing but the frame: the
//! boxes are those of separate trackers, bit for bit, whatever the number of threads.

use crate::error::{Error, Result};
use crate::image::Frame;
use crate::params::Params;
use crate::tracker::{check_same_size, BBox, Track, Tracker};

/// The identifier of one target of a [`MultiTracker`]: unique for the tracker's lifetime, never
/// reused after [`MultiTracker::remove`]. Identifiers count up from 1 in the order targets are
/// added.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TargetId(pub u64);

impl std::fmt::Display for TargetId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// One target's result of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetTrack {
    /// The target.
    pub id: TargetId,
    /// Its box, confidence and state in this frame.
    pub track: Track,
}

/// One target: its tracker and the result of its last update.
#[derive(Debug)]
struct Target {
    id: TargetId,
    tracker: Tracker,
    /// The newest update's outcome (written by the worker threads, read in id order).
    last: Option<Result<Track>>,
}

/// Several targets tracked in one video, each by its own [`Tracker`], updated in parallel.
///
/// ```
/// use amcf::{BBox, Frame, MultiTracker, Params};
/// // A 96x64 gray frame with two bright squares that move apart by 2 pixels.
/// let paint = |shift: usize| {
///     let mut img = vec![40u8; 96 * 64];
///     for y in 24..40 {
///         for x in (16 - shift..32 - shift).chain(60 + shift..76 + shift) {
///             img[y * 96 + x] = 220;
///         }
///     }
///     img
/// };
/// let mut multi = MultiTracker::new(Params::default())?.with_threads(2)?;
/// let first = paint(0);
/// let frame = Frame::gray(&first, 96, 64)?;
/// let left = multi.add(&frame, BBox::new(16.0, 24.0, 16.0, 16.0))?;
/// let right = multi.add(&frame, BBox::new(60.0, 24.0, 16.0, 16.0))?;
/// let next = paint(2);
/// let tracks = multi.update(&Frame::gray(&next, 96, 64)?)?;
/// assert_eq!((tracks[0].id, tracks[1].id), (left, right));
/// assert!((tracks[0].track.bbox.x - 14.0).abs() <= 2.0);
/// assert!((tracks[1].track.bbox.x - 62.0).abs() <= 2.0);
/// # Ok::<(), amcf::Error>(())
/// ```
#[derive(Debug)]
pub struct MultiTracker {
    params: Params,
    /// In the order of their identifiers.
    targets: Vec<Target>,
    next_id: u64,
    /// `[height, width]` of the targets' frames (`None` while there are none).
    image_hw: Option<[usize; 2]>,
    /// `None`: rayon's global pool; `Some(None)`: in the calling thread.
    pool: Option<Option<rayon::ThreadPool>>,
}

impl MultiTracker {
    /// A tracker without targets; `params` (validated here) are those of the targets added with
    /// [`add`](Self::add). Updates run on rayon's global pool (one thread per core) until
    /// [`with_threads`](Self::with_threads) says otherwise.
    pub fn new(params: Params) -> Result<Self> {
        params.validate()?;
        Ok(MultiTracker {
            params,
            targets: Vec::new(),
            next_id: 1,
            image_hw: None,
            pool: None,
        })
    }

    /// Updates on `threads` threads of a pool of this tracker's own (1: in the calling thread,
    /// with no pool at all; 0: rayon's global pool). The boxes do not depend on it.
    pub fn with_threads(mut self, threads: usize) -> Result<Self> {
        self.pool = match threads {
            0 => None,
            1 => Some(None),
            n => Some(Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::InvalidParams {
                        name: "threads",
                        reason: format!("no thread pool of {n} threads: {e}"),
                    })?,
            )),
        };
        Ok(self)
    }

    /// The parameters of targets added with [`add`](Self::add).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Adds a target with its box in `frame` (the frame the next [`update`](Self::update) follows)
    /// and returns its identifier. Every target must be added on frames of one size.
    pub fn add(&mut self, frame: &Frame, bbox: BBox) -> Result<TargetId> {
        let params = self.params.clone();
        self.add_with_params(frame, bbox, params)
    }

    /// [`add`](Self::add) with parameters of this target's own (another preset, say).
    pub fn add_with_params(
        &mut self,
        frame: &Frame,
        bbox: BBox,
        params: Params,
    ) -> Result<TargetId> {
        self.check_size(frame)?;
        let mut tracker = Tracker::new(params)?;
        tracker.init(frame, bbox)?;
        let id = TargetId(self.next_id);
        self.next_id += 1;
        self.image_hw = Some([frame.height(), frame.width()]);
        self.targets.push(Target {
            id,
            tracker,
            last: None,
        });
        Ok(id)
    }

    /// Starts target `id` again from `bbox` in `frame` (a correction), keeping its identifier and
    /// its parameters.
    pub fn reinit(&mut self, id: TargetId, frame: &Frame, bbox: BBox) -> Result<()> {
        self.check_size(frame)?;
        let target = self
            .targets
            .iter_mut()
            .find(|t| t.id == id)
            .ok_or(Error::UnknownTarget(id.0))?;
        let mut tracker = Tracker::new(target.tracker.params().clone())?;
        tracker.init(frame, bbox)?;
        target.tracker = tracker;
        target.last = None;
        Ok(())
    }

    /// Removes target `id`; whether it was there. Without targets, frames of any size may follow.
    pub fn remove(&mut self, id: TargetId) -> bool {
        let before = self.targets.len();
        self.targets.retain(|t| t.id != id);
        if self.targets.is_empty() {
            self.image_hw = None;
        }
        self.targets.len() != before
    }

    /// How many targets are tracked.
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// Whether no target is tracked.
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// The targets' identifiers, in the order they were added.
    pub fn ids(&self) -> impl Iterator<Item = TargetId> + '_ {
        self.targets.iter().map(|t| t.id)
    }

    /// Target `id`'s tracker (its box, parameters and internals).
    pub fn tracker(&self, id: TargetId) -> Option<&Tracker> {
        self.targets.iter().find(|t| t.id == id).map(|t| &t.tracker)
    }

    /// Tracks every target into the next frame; one [`TargetTrack`] per target, in the order they
    /// were added.
    pub fn update(&mut self, frame: &Frame) -> Result<Vec<TargetTrack>> {
        let mut out = Vec::with_capacity(self.targets.len());
        self.update_into(frame, &mut out)?;
        Ok(out)
    }

    /// [`update`](Self::update) into a buffer the caller keeps (no allocation once it has grown
    /// to the number of targets). On an error no target has moved.
    pub fn update_into(&mut self, frame: &Frame, out: &mut Vec<TargetTrack>) -> Result<()> {
        out.clear();
        self.check_size(frame)?;
        let targets = &mut self.targets;
        let step = |t: &mut Target| t.last = Some(t.tracker.update(frame));
        match (&self.pool, targets.len()) {
            (Some(Some(pool)), 2..) => pool.install(|| par_each(targets, &step)),
            (None, 2..) => par_each(targets, &step),
            // One thread, or one target, which gains nothing from a pool but its dispatch cost.
            _ => targets.iter_mut().for_each(step),
        }
        for t in targets.iter_mut() {
            match t.last.take() {
                Some(Ok(track)) => out.push(TargetTrack { id: t.id, track }),
                Some(Err(e)) => return Err(e),
                None => return Err(Error::NotInitialised),
            }
        }
        Ok(())
    }

    /// Every target's frame has the size of `frame` (a new target, or an update).
    fn check_size(&self, frame: &Frame) -> Result<()> {
        self.image_hw
            .map_or(Ok(()), |hw| check_same_size(hw, frame))
    }
}

/// `step` on every target, in parallel on the current rayon pool.
fn par_each(targets: &mut [Target], step: &(impl Fn(&mut Target) + Sync)) {
    use rayon::prelude::*;
    // One target per task: a target's update (2-10 ms) dwarfs the cost of a task.
    targets.par_iter_mut().with_max_len(1).for_each(step);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Frame;

    /// A 160x120 gray scene with `n` textured squares moving on their own paths.
    fn scene(n: usize, t: usize) -> Vec<u8> {
        let (w, h) = (160usize, 120usize);
        let mut img: Vec<u8> = (0..w * h).map(|i| ((i * 7919) % 61) as u8 + 30).collect();
        for k in 0..n {
            let (x0, y0) = (
                10 + 36 * (k % 4) + t * (k % 3),
                12 + 50 * (k / 4) + t * (k % 2),
            );
            for y in y0..y0 + 18 {
                for x in x0..x0 + 18 {
                    img[y * w + x] = (150 + ((x - x0) * 5 + (y - y0) * 3 + 20 * k) % 100) as u8;
                }
            }
        }
        img
    }

    fn first_box(k: usize) -> BBox {
        BBox::new(
            (10 + 36 * (k % 4)) as f64,
            (12 + 50 * (k / 4)) as f64,
            18.0,
            18.0,
        )
    }

    /// The boxes of `n` separate trackers over `frames` frames.
    fn separate(n: usize, frames: usize, params: &Params) -> Vec<Vec<Track>> {
        (0..n)
            .map(|k| {
                let mut t = Tracker::new(params.clone()).unwrap();
                let img = scene(n, 0);
                t.init(&Frame::gray(&img, 160, 120).unwrap(), first_box(k))
                    .unwrap();
                (1..frames)
                    .map(|f| {
                        let img = scene(n, f);
                        t.update(&Frame::gray(&img, 160, 120).unwrap()).unwrap()
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_boxes_are_those_of_separate_trackers_on_any_number_of_threads() {
        let (n, frames) = (6, 12);
        for preset in [crate::Preset::Uavdt, crate::Preset::Robust] {
            let params = Params::preset(preset);
            let want = separate(n, frames, &params);
            for threads in [1, 2, 3, 0] {
                let mut multi = MultiTracker::new(params.clone())
                    .unwrap()
                    .with_threads(threads)
                    .unwrap();
                let img = scene(n, 0);
                let frame = Frame::gray(&img, 160, 120).unwrap();
                let ids: Vec<_> = (0..n)
                    .map(|k| multi.add(&frame, first_box(k)).unwrap())
                    .collect();
                assert_eq!(ids, (1..=n as u64).map(TargetId).collect::<Vec<_>>());
                let mut out = Vec::new();
                for f in 1..frames {
                    let img = scene(n, f);
                    multi
                        .update_into(&Frame::gray(&img, 160, 120).unwrap(), &mut out)
                        .unwrap();
                    assert_eq!(out.len(), n);
                    for (k, got) in out.iter().enumerate() {
                        assert_eq!(got.id, ids[k]);
                        assert_eq!(got.track, want[k][f - 1], "{preset:?}, {threads} threads");
                    }
                }
            }
        }
    }

    #[test]
    fn targets_come_and_go_with_stable_ids() {
        let mut multi = MultiTracker::new(Params::default())
            .unwrap()
            .with_threads(2)
            .unwrap();
        let img = scene(3, 0);
        let frame = Frame::gray(&img, 160, 120).unwrap();
        assert!(multi.update(&frame).unwrap().is_empty());
        let a = multi.add(&frame, first_box(0)).unwrap();
        let b = multi.add(&frame, first_box(1)).unwrap();
        let img = scene(3, 1);
        let frame = Frame::gray(&img, 160, 120).unwrap();
        assert_eq!(multi.update(&frame).unwrap().len(), 2);
        // A target added at a later frame; a removed one's id is not reused.
        let c = multi.add(&frame, first_box(2)).unwrap();
        assert!(multi.remove(b));
        assert!(!multi.remove(b));
        let d = multi.add(&frame, first_box(1)).unwrap();
        assert_eq!((a, c, d), (TargetId(1), TargetId(3), TargetId(4)));
        let img = scene(3, 2);
        let tracks = multi.update(&Frame::gray(&img, 160, 120).unwrap()).unwrap();
        let ids: Vec<_> = tracks.iter().map(|t| t.id).collect();
        assert_eq!(ids, [a, c, d]);
        assert_eq!(multi.ids().collect::<Vec<_>>(), [a, c, d]);
        assert!(multi.tracker(b).is_none());
        assert!(multi.tracker(c).is_some());
    }

    #[test]
    fn bad_input_is_an_error_and_moves_no_target() {
        let mut multi = MultiTracker::new(Params::default()).unwrap();
        let img = scene(2, 0);
        let frame = Frame::gray(&img, 160, 120).unwrap();
        let a = multi.add(&frame, first_box(0)).unwrap();
        let before = multi.tracker(a).unwrap().bbox();
        let small = vec![0u8; 80 * 60];
        let other = Frame::gray(&small, 80, 60).unwrap();
        assert!(matches!(
            multi.update(&other),
            Err(Error::FrameSizeChanged { .. })
        ));
        assert!(matches!(
            multi.add(&other, BBox::new(1.0, 1.0, 10.0, 10.0)),
            Err(Error::FrameSizeChanged { .. })
        ));
        assert_eq!(multi.tracker(a).unwrap().bbox(), before);
        assert!(matches!(
            multi.add(&frame, BBox::new(f64::NAN, 1.0, 10.0, 10.0)),
            Err(Error::InvalidBox(_))
        ));
        assert_eq!(
            multi.reinit(TargetId(9), &frame, first_box(1)),
            Err(Error::UnknownTarget(9))
        );
        // A failed add takes no identifier.
        assert_eq!(multi.add(&frame, first_box(1)).unwrap(), TargetId(2));
        multi.reinit(a, &frame, first_box(1)).unwrap();
        assert_eq!(multi.tracker(a).unwrap().bbox(), Some(first_box(1)));
    }
}
