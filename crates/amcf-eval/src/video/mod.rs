//! Video in, pictures out: decoding video files into frames for the tracker and writing the
//! tracked frames, annotated, as an MP4 (feature `video`), an animated GIF or a folder of PNGs.
//!
//! Video files go through the system FFmpeg libraries (crate `ffmpeg-next`, FFmpeg 5.1 as in
//! Debian bookworm): the container's best video stream is decoded single-threaded (the tracker
//! has the other core) and converted to packed RGB24 with swscale. Frames are numbered 1, 2, ...
//! in presentation order, so `--start 10` is the tenth picture shown.

use std::path::{Path, PathBuf};
use std::sync::mpsc::SyncSender;
use std::thread::JoinHandle;

use crate::dataset::OwnedFrame;
use crate::metrics::{EvalError, Result};
pub use crate::render::{annotate, annotate_with, Drawing};
use crate::render::{GifOptions, GifWriter, RgbFrame};

#[cfg(feature = "video")]
pub use ffmpeg::{probe, VideoInfo, VideoSource, VideoWriter};

/// What [`FrameSink`] writes, chosen by the output path's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RenderKind {
    /// `.mp4`, `.mkv`, `.avi`, `.mov`: a video file (feature `video`).
    Video,
    /// `.gif`: an animated GIF.
    Gif,
    /// Anything else: a folder of `000001.png`, ... named by source frame number.
    PngFolder,
}

impl RenderKind {
    /// The kind of output `path` asks for, or [`EvalError::VideoUnsupported`] for a video
    /// without the `video` feature (to fail before tracking, not at the first frame).
    pub fn supported(path: &Path) -> Result<Self> {
        match Self::of(path) {
            RenderKind::Video if !cfg!(feature = "video") => Err(EvalError::VideoUnsupported {
                path: path.to_path_buf(),
            }),
            kind => Ok(kind),
        }
    }

    /// The kind of output `path` asks for.
    pub fn of(path: &Path) -> Self {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("mp4" | "mkv" | "avi" | "mov") => RenderKind::Video,
            Some("gif") => RenderKind::Gif,
            _ => RenderKind::PngFolder,
        }
    }
}

/// Longest side of rendered GIFs: larger frames are downscaled by an integer factor (GIFs of
/// full-HD frames are huge and slow to quantise).
pub const GIF_MAX_SIDE: usize = 960;

/// A stream of rendered frames going to an MP4/MKV/AVI file, a GIF or a PNG folder.
pub struct FrameSink {
    inner: Sink,
    path: PathBuf,
}

enum Sink {
    Gif(Box<GifWriter>),
    Pngs(PathBuf),
    #[cfg(feature = "video")]
    Video(Box<VideoWriter>),
}

impl FrameSink {
    /// Creates the output at `path` for frames of `width` x `height` played at `fps` frames per
    /// second. A video path without the `video` feature gives [`EvalError::VideoUnsupported`].
    pub fn create(path: &Path, width: usize, height: usize, fps: f64) -> Result<Self> {
        let fps = if fps.is_finite() && fps > 0.0 {
            fps
        } else {
            25.0
        };
        let inner = match RenderKind::of(path) {
            RenderKind::Gif => {
                let opts = GifOptions {
                    frame_delay_ms: (1000.0 / fps).round() as u32,
                    downscale: width.max(height).div_ceil(GIF_MAX_SIDE).max(1),
                    ..GifOptions::default()
                };
                Sink::Gif(Box::new(GifWriter::create(path, width, height, opts)?))
            }
            RenderKind::PngFolder => {
                std::fs::create_dir_all(path).map_err(|source| EvalError::Io {
                    path: path.to_path_buf(),
                    source,
                })?;
                Sink::Pngs(path.to_path_buf())
            }
            #[cfg(feature = "video")]
            RenderKind::Video => {
                Sink::Video(Box::new(VideoWriter::create(path, width, height, fps)?))
            }
            #[cfg(not(feature = "video"))]
            RenderKind::Video => {
                return Err(EvalError::VideoUnsupported {
                    path: path.to_path_buf(),
                })
            }
        };
        Ok(Self {
            inner,
            path: path.to_path_buf(),
        })
    }

    /// Where the frames go.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends the frame with 1-based source frame `number` (names the PNG file).
    pub fn push(&mut self, number: usize, frame: &RgbFrame) -> Result<()> {
        match &mut self.inner {
            Sink::Gif(w) => Ok(w.push(frame)?),
            Sink::Pngs(dir) => Ok(crate::render::write_png(
                frame,
                &dir.join(format!("{number:06}.png")),
            )?),
            #[cfg(feature = "video")]
            Sink::Video(w) => w.push(frame),
        }
    }

    /// Completes the file (GIF trailer, video trailer).
    pub fn finish(self) -> Result<()> {
        match self.inner {
            Sink::Gif(w) => Ok(w.finish()?),
            Sink::Pngs(_) => Ok(()),
            #[cfg(feature = "video")]
            Sink::Video(w) => w.finish(),
        }
    }
}

/// A [`FrameSink`] fed from a thread of its own: frames are annotated and encoded while the
/// caller tracks the next ones. The sink is created at the first frame, with its size.
pub struct RenderThread {
    tx: Option<SyncSender<RenderJob>>,
    worker: Option<JoinHandle<Result<()>>>,
    path: PathBuf,
}

struct RenderJob {
    number: usize,
    frame: OwnedFrame,
    drawing: Drawing,
}

impl RenderThread {
    /// Frames queued for rendering before [`RenderThread::push`] waits.
    pub const DEFAULT_CAPACITY: usize = 3;

    /// Starts a thread writing to `path` (kind by extension, see [`RenderKind`]) at `fps`.
    pub fn spawn(path: &Path, fps: f64, capacity: usize) -> Result<Self> {
        RenderKind::supported(path)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<RenderJob>(capacity.max(1));
        let out = path.to_path_buf();
        let worker = std::thread::Builder::new()
            .name("amcf-render".into())
            .spawn(move || {
                let mut sink: Option<FrameSink> = None;
                for job in rx {
                    let img = annotate_with(job.frame, &job.drawing);
                    let s = match &mut sink {
                        Some(s) => s,
                        None => sink.insert(FrameSink::create(&out, img.width, img.height, fps)?),
                    };
                    s.push(job.number, &img)?;
                }
                sink.map_or(Ok(()), FrameSink::finish)
            })
            .map_err(|source| EvalError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Ok(Self {
            tx: Some(tx),
            worker: Some(worker),
            path: path.to_path_buf(),
        })
    }

    /// Queues frame `number` with what to draw on it; returns the thread's error if it has
    /// stopped.
    pub fn push(
        &mut self,
        number: usize,
        frame: OwnedFrame,
        drawing: impl Into<Drawing>,
    ) -> Result<()> {
        let job = RenderJob {
            number,
            frame,
            drawing: drawing.into(),
        };
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(job).is_ok());
        if sent {
            Ok(())
        } else {
            // The worker has hung up: it failed, and says why when joined.
            self.join()
        }
    }

    /// Renders the queued frames, completes the file and returns the first error.
    pub fn finish(mut self) -> Result<()> {
        self.join()
    }

    fn join(&mut self) -> Result<()> {
        self.tx = None;
        match self.worker.take().map(JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(e))) => Err(e),
            Some(Err(_)) => Err(EvalError::Io {
                path: self.path.clone(),
                source: std::io::Error::other("the rendering thread stopped unexpectedly"),
            }),
        }
    }
}

impl Drop for RenderThread {
    fn drop(&mut self) {
        // Completes what was queued (e.g. when tracking failed part way).
        let _ = self.join();
    }
}

#[cfg(feature = "video")]
mod ffmpeg {
    use std::path::{Path, PathBuf};
    use std::sync::OnceLock;

    use amcf::PixelFormat;
    use ff::format::Pixel;
    use ff::software::scaling;
    use ffmpeg_next as ff;

    use crate::dataset::OwnedFrame;
    use crate::frames::{FrameSelection, SourceFrame};
    use crate::metrics::{EvalError, Result};
    use crate::render::RgbFrame;

    /// Initialises FFmpeg once, keeping its own log quiet: failures reach the user as errors.
    fn init(path: &Path) -> Result<()> {
        static INIT: OnceLock<std::result::Result<(), ff::Error>> = OnceLock::new();
        let r = *INIT.get_or_init(|| {
            ff::init()?;
            ff::log::set_level(ff::log::Level::Fatal);
            Ok(())
        });
        r.map_err(fail(path, None, "cannot initialise FFmpeg"))
    }

    fn fail<'a>(
        path: &'a Path,
        frame: Option<usize>,
        what: &'a str,
    ) -> impl FnOnce(ff::Error) -> EvalError + 'a {
        move |e| EvalError::Video {
            path: path.to_path_buf(),
            frame,
            reason: format!("{what}: {e}"),
        }
    }

    fn invalid(path: &Path, frame: Option<usize>, reason: String) -> EvalError {
        EvalError::Video {
            path: path.to_path_buf(),
            frame,
            reason,
        }
    }

    fn is_again(e: &ff::Error) -> bool {
        matches!(e, ff::Error::Other { errno } if *errno == ff::util::error::EAGAIN)
    }

    /// What a video file holds, read from its container without decoding.
    #[derive(Debug, Clone, PartialEq)]
    pub struct VideoInfo {
        /// Frame width in pixels.
        pub width: usize,
        /// Frame height in pixels.
        pub height: usize,
        /// Number of frames: the container's count, else duration x frame rate (an estimate).
        pub frame_count: Option<usize>,
        /// Average frames per second.
        pub frame_rate: Option<f64>,
        /// The codec's name, e.g. `h264`.
        pub codec: String,
    }

    /// Opens `path`, finds its best video stream and a decoder for it.
    fn open(path: &Path) -> Result<(ff::format::context::Input, usize, ff::decoder::Video)> {
        init(path)?;
        let input = ff::format::input(&path).map_err(fail(
            path,
            None,
            "cannot open (not a video file, or a format this FFmpeg does not read)",
        ))?;
        let stream = input
            .streams()
            .best(ff::media::Type::Video)
            .ok_or_else(|| invalid(path, None, "the file holds no video stream".into()))?;
        let index = stream.index();
        let ctx = ff::codec::context::Context::from_parameters(stream.parameters()).map_err(
            fail(path, None, "cannot read the stream's codec parameters"),
        )?;
        let decoder =
            ctx.decoder()
                .video()
                .map_err(fail(path, None, "no decoder for this video codec"))?;
        Ok((input, index, decoder))
    }

    /// Reads a video file's size, frame count and rate.
    pub fn probe(path: &Path) -> Result<VideoInfo> {
        let (input, index, decoder) = open(path)?;
        let (width, height) = (decoder.width() as usize, decoder.height() as usize);
        if width == 0 || height == 0 {
            return Err(invalid(path, None, format!("frames of {width}x{height}")));
        }
        let stream = input
            .stream(index)
            .ok_or_else(|| invalid(path, None, "the video stream vanished".into()))?;
        let valid =
            |r: ff::Rational| (r.numerator() > 0 && r.denominator() > 0).then(|| f64::from(r));
        // The average rate is biased on short clips (n frames over n - 1 intervals plus one
        // frame's duration); the nominal rate is exact for constant-rate video, but can be a
        // timestamp resolution for variable-rate video: take it when the two roughly agree.
        let frame_rate = match (valid(stream.avg_frame_rate()), valid(stream.rate())) {
            (Some(avg), Some(nominal)) if (avg / nominal - 1.0).abs() < 0.15 => Some(nominal),
            (Some(avg), _) => Some(avg),
            (None, nominal) => nominal,
        };
        let seconds = if stream.duration() > 0 {
            Some(stream.duration() as f64 * f64::from(stream.time_base()))
        } else if input.duration() > 0 {
            Some(input.duration() as f64 / f64::from(ff::ffi::AV_TIME_BASE))
        } else {
            None
        };
        let frame_count = if stream.frames() > 0 {
            Some(stream.frames() as usize)
        } else {
            seconds
                .zip(frame_rate)
                .map(|(s, r)| (s * r).round() as usize)
        };
        Ok(VideoInfo {
            width,
            height,
            frame_count,
            frame_rate,
            codec: decoder
                .codec()
                .map(|c| c.name().to_string())
                .unwrap_or_default(),
        })
    }

    /// The selected frames of a video file as RGB, decoded on demand. Not `Send` (swscale's
    /// context): run it on a thread of its own with [`crate::source::Prefetch::spawn`].
    pub struct VideoSource {
        path: PathBuf,
        input: ff::format::context::Input,
        stream: usize,
        decoder: ff::decoder::Video,
        scaler: Option<scaling::Context>,
        decoded: ff::frame::Video,
        rgb: ff::frame::Video,
        /// Output size: the first frame's (later frames of another size are scaled to it).
        size: Option<(u32, u32)>,
        selection: FrameSelection,
        /// Frames decoded so far (the number of the last one).
        decoded_count: usize,
        yielded: usize,
        eof_sent: bool,
        done: bool,
    }

    impl VideoSource {
        /// Opens `path` for the frames `selection` selects.
        pub fn open(path: &Path, selection: FrameSelection) -> Result<Self> {
            let (input, stream, decoder) = open(path)?;
            Ok(Self {
                path: path.to_path_buf(),
                input,
                stream,
                decoder,
                scaler: None,
                decoded: ff::frame::Video::empty(),
                rgb: ff::frame::Video::empty(),
                size: None,
                selection,
                decoded_count: 0,
                yielded: 0,
                eof_sent: false,
                done: false,
            })
        }

        fn next_selected(&mut self) -> Result<Option<SourceFrame>> {
            loop {
                match self.decoder.receive_frame(&mut self.decoded) {
                    Ok(()) => {
                        self.decoded_count += 1;
                        let n = self.decoded_count;
                        if self.selection.is_past_end(n) {
                            return Ok(None);
                        }
                        if self.selection.contains(n) {
                            self.yielded += 1;
                            return self.convert(n).map(Some);
                        }
                    }
                    Err(e) if is_again(&e) => self.feed()?,
                    Err(ff::Error::Eof) => {
                        if self.decoded_count == 0 {
                            return Err(invalid(
                                &self.path,
                                Some(1),
                                "no frame could be decoded (the file may be truncated or corrupt)"
                                    .into(),
                            ));
                        }
                        if self.yielded == 0 {
                            return Err(self
                                .selection
                                .past_end_error(self.decoded_count, &self.path));
                        }
                        return Ok(None);
                    }
                    Err(e) => {
                        let n = Some(self.decoded_count + 1);
                        return Err(fail(&self.path, n, "cannot decode")(e));
                    }
                }
            }
        }

        /// Sends the next packet of the video stream (or the end of stream) to the decoder.
        fn feed(&mut self) -> Result<()> {
            let n = Some(self.decoded_count + 1);
            if self.eof_sent {
                return Err(invalid(
                    &self.path,
                    n,
                    "the decoder wants data after the end of the stream".into(),
                ));
            }
            loop {
                let mut packet = ff::Packet::empty();
                match packet.read(&mut self.input) {
                    Ok(()) if packet.stream() == self.stream => {
                        return self.decoder.send_packet(&packet).map_err(fail(
                            &self.path,
                            n,
                            "cannot decode",
                        ));
                    }
                    Ok(()) => continue,
                    Err(ff::Error::Eof) => {
                        self.eof_sent = true;
                        return self.decoder.send_eof().map_err(fail(
                            &self.path,
                            n,
                            "cannot decode",
                        ));
                    }
                    Err(e) => return Err(fail(&self.path, n, "cannot read")(e)),
                }
            }
        }

        /// Converts the decoded picture to packed RGB24 at the output size.
        fn convert(&mut self, n: usize) -> Result<SourceFrame> {
            let d = &self.decoded;
            let (w, h, format) = (d.width(), d.height(), d.format());
            let (ow, oh) = *self.size.get_or_insert((w, h));
            let stale = self.scaler.as_ref().map_or(true, |s| {
                let i = s.input();
                (i.format, i.width, i.height) != (format, w, h)
            });
            if stale {
                let s = scaling::Context::get(
                    format,
                    w,
                    h,
                    Pixel::RGB24,
                    ow,
                    oh,
                    scaling::Flags::BICUBIC,
                )
                .map_err(fail(
                    &self.path,
                    Some(n),
                    "cannot convert this pixel format to RGB",
                ))?;
                self.scaler = Some(s);
            }
            if let Some(s) = self.scaler.as_mut() {
                s.run(&self.decoded, &mut self.rgb).map_err(fail(
                    &self.path,
                    Some(n),
                    "cannot convert to RGB",
                ))?;
            }
            let (ow, oh) = (ow as usize, oh as usize);
            let stride = self.rgb.stride(0);
            let plane = self.rgb.data(0);
            let mut data = Vec::with_capacity(ow * oh * 3);
            for y in 0..oh {
                data.extend_from_slice(&plane[y * stride..y * stride + ow * 3]);
            }
            let frame = OwnedFrame::new(ow, oh, PixelFormat::Rgb8, data)
                .ok_or_else(|| invalid(&self.path, Some(n), format!("frame of {ow}x{oh}")))?;
            Ok(SourceFrame { number: n, frame })
        }
    }

    impl Iterator for VideoSource {
        type Item = Result<SourceFrame>;

        fn next(&mut self) -> Option<Self::Item> {
            if self.done {
                return None;
            }
            let r = self.next_selected();
            // Fused after the end or an error.
            self.done = !matches!(r, Ok(Some(_)));
            r.transpose()
        }
    }

    /// Writes RGB frames as H.264 (libx264, CRF 20) or, without libx264, MPEG-4 part 2, in the
    /// container named by the file's extension (`.mp4`, `.mkv`, `.avi`, ...). Odd sizes lose
    /// their last column or row (4:2:0 chroma needs even sizes).
    pub struct VideoWriter {
        path: PathBuf,
        output: ff::format::context::Output,
        encoder: ff::encoder::video::Encoder,
        stream: usize,
        encoder_time_base: ff::Rational,
        stream_time_base: ff::Rational,
        scaler: scaling::Context,
        rgb: ff::frame::Video,
        yuv: ff::frame::Video,
        in_size: (usize, usize),
        frames: usize,
        codec: String,
    }

    impl VideoWriter {
        /// Creates `path` for frames of `width` x `height` at `fps` frames per second.
        pub fn create(path: &Path, width: usize, height: usize, fps: f64) -> Result<Self> {
            init(path)?;
            let (ew, eh) = (width & !1, height & !1);
            if ew == 0 || eh == 0 || ew > 16384 || eh > 16384 {
                return Err(invalid(
                    path,
                    None,
                    format!("cannot encode frames of {width}x{height}"),
                ));
            }
            let mut output =
                ff::format::output(&path).map_err(fail(path, None, "cannot create"))?;
            let codec = ff::encoder::find_by_name("libx264")
                .or_else(|| ff::encoder::find(ff::codec::Id::MPEG4))
                .ok_or_else(|| {
                    invalid(
                        path,
                        None,
                        "this FFmpeg has neither an H.264 nor an MPEG-4 encoder".into(),
                    )
                })?;
            let name = codec.name().to_string();
            let global_header = output
                .format()
                .flags()
                .contains(ff::format::Flags::GLOBAL_HEADER);
            let mut ost =
                output
                    .add_stream(codec)
                    .map_err(fail(path, None, "cannot add a video stream"))?;
            let stream = ost.index();
            let mut enc = ff::codec::context::Context::from_parameters(ost.parameters())
                .map_err(fail(path, None, "cannot set up the encoder"))?
                .encoder()
                .video()
                .map_err(fail(path, None, "cannot set up the encoder"))?;
            let rate = ff::Rational::from(fps);
            let time_base = rate.invert();
            enc.set_width(ew as u32);
            enc.set_height(eh as u32);
            enc.set_format(Pixel::YUV420P);
            enc.set_frame_rate(Some(rate));
            enc.set_time_base(time_base);
            if global_header {
                enc.set_flags(ff::codec::Flags::GLOBAL_HEADER);
            }
            let mut opts = ff::Dictionary::new();
            if name == "libx264" {
                // The context was allocated without the codec, so it holds FFmpeg's generic
                // defaults, which libx264 rejects: restore libx264's own (-1: "x264 decides").
                for key in [
                    "bf",
                    "g",
                    "i_qfactor",
                    "b_qfactor",
                    "qmin",
                    "qmax",
                    "qdiff",
                    "qblur",
                    "qcomp",
                    "refs",
                    "me_range",
                    "keyint_min",
                    "cmp",
                ] {
                    opts.set(key, "-1");
                }
                opts.set("b", "0");
                opts.set("preset", "veryfast");
                opts.set("crf", "20");
            } else {
                // MPEG-4 part 2's default of 200 kbit/s smears boxes and text: ~0.2 bit/pixel.
                enc.set_bit_rate(((ew * eh) as f64 * fps * 0.2) as usize);
            }
            let encoder = enc.open_as_with(codec, opts).map_err(fail(
                path,
                None,
                "cannot open the encoder",
            ))?;
            ost.set_parameters(&encoder);
            // Containers that keep a frame rate (AVI) take it from the stream.
            ost.set_time_base(time_base);
            ost.set_rate(rate);
            ost.set_avg_frame_rate(rate);
            output
                .write_header()
                .map_err(fail(path, None, "cannot write the header"))?;
            let stream_time_base = output
                .stream(stream)
                .map(|s| s.time_base())
                .unwrap_or(time_base);
            let scaler = scaling::Context::get(
                Pixel::RGB24,
                ew as u32,
                eh as u32,
                Pixel::YUV420P,
                ew as u32,
                eh as u32,
                scaling::Flags::BICUBIC,
            )
            .map_err(fail(path, None, "cannot convert RGB to YUV"))?;
            Ok(Self {
                path: path.to_path_buf(),
                output,
                encoder,
                stream,
                encoder_time_base: time_base,
                stream_time_base,
                scaler,
                rgb: ff::frame::Video::new(Pixel::RGB24, ew as u32, eh as u32),
                yuv: ff::frame::Video::new(Pixel::YUV420P, ew as u32, eh as u32),
                in_size: (width, height),
                frames: 0,
                codec: name,
            })
        }

        /// The encoder used (`libx264` or `mpeg4`).
        pub fn codec(&self) -> &str {
            &self.codec
        }

        /// Appends one frame; it must have the size given to [`VideoWriter::create`].
        pub fn push(&mut self, frame: &RgbFrame) -> Result<()> {
            let n = Some(self.frames + 1);
            if (frame.width, frame.height) != self.in_size
                || frame.data.len() != frame.width * frame.height * 3
            {
                return Err(invalid(
                    &self.path,
                    n,
                    format!(
                        "frame of {}x{} in a video of {}x{} frames",
                        frame.width, frame.height, self.in_size.0, self.in_size.1
                    ),
                ));
            }
            let (ew, eh) = (self.rgb.width() as usize, self.rgb.height() as usize);
            let stride = self.rgb.stride(0);
            let plane = self.rgb.data_mut(0);
            for y in 0..eh {
                let src = &frame.data[y * frame.width * 3..][..ew * 3];
                plane[y * stride..y * stride + ew * 3].copy_from_slice(src);
            }
            self.scaler.run(&self.rgb, &mut self.yuv).map_err(fail(
                &self.path,
                n,
                "cannot convert RGB to YUV",
            ))?;
            self.yuv.set_pts(Some(self.frames as i64));
            self.encoder
                .send_frame(&self.yuv)
                .map_err(fail(&self.path, n, "cannot encode"))?;
            self.frames += 1;
            self.write_packets()
        }

        /// Moves every packet the encoder has ready into the file.
        fn write_packets(&mut self) -> Result<()> {
            let mut packet = ff::Packet::empty();
            loop {
                match self.encoder.receive_packet(&mut packet) {
                    Ok(()) => {
                        packet.set_stream(self.stream);
                        // One frame long: without a duration the MP4 muxer's edit list ends
                        // before the last frame, and players drop it.
                        packet.set_duration(1);
                        packet.rescale_ts(self.encoder_time_base, self.stream_time_base);
                        packet.write_interleaved(&mut self.output).map_err(fail(
                            &self.path,
                            Some(self.frames),
                            "cannot write",
                        ))?;
                    }
                    Err(e) if is_again(&e) => return Ok(()),
                    Err(ff::Error::Eof) => return Ok(()),
                    Err(e) => return Err(fail(&self.path, Some(self.frames), "cannot encode")(e)),
                }
            }
        }

        /// Flushes the encoder and writes the trailer.
        pub fn finish(mut self) -> Result<()> {
            self.encoder
                .send_eof()
                .map_err(fail(&self.path, None, "cannot finish encoding"))?;
            self.write_packets()?;
            self.output
                .write_trailer()
                .map_err(fail(&self.path, None, "cannot write the trailer"))
        }
    }
}

#[cfg(test)]
mod tests;
