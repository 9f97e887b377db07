//! Per-stage benchmarks of one tracker frame (docs/performance.md), on the geometry of boat1
//! (UAV123@10fps, 1280×720, a 155×319 target: search area 391×555, filter 44×31) unless named
//! otherwise. Run with `cargo bench -p amcf --bench stages`.

use amcf::channel_weights::ChannelWeights;
use amcf::colour::{ColourModel, ColourScratch};
use amcf::features::colornames::color_names;
use amcf::features::fhog::Fhog;
use amcf::features::{FeatureExtractor, CHANNELS};
use amcf::filter::CorrelationFilter;
use amcf::fourier::{Fft2, C32};
use amcf::image::resize::Resizer;
use amcf::image::subwindow::{get_scale_subwindow, get_subwindow};
use amcf::labels::gaussian_response;
use amcf::phash::PerceptualHash;
use amcf::scale::ScaleFilter;
use amcf::{BBox, Frame, ImageBuf, Params, Preset, Tracker};
use divan::{black_box, Bencher};

fn main() {
    divan::main();
}

const W: usize = 1280;
const H: usize = 720;
/// Boat1's first-frame centre `[cy, cx]` (1-based) and geometry.
const POS: [f64; 2] = [487.5, 470.5];
const TARGET: [usize; 2] = [319, 155];
const BG: [usize; 2] = [555, 391];
const NORM_BG: [usize; 2] = [179, 126];
const CT: [usize; 2] = [1665, 1173];
const NORM_CT: [usize; 2] = [537, 378];
const CF: [usize; 2] = [44, 31];
const SCALE_MODEL: [usize; 2] = [32, 15];

/// A textured RGB frame (deterministic).
fn frame_data() -> Vec<u8> {
    (0..W * H * 3)
        .map(|i| {
            let (p, c) = (i / 3, i % 3);
            let (x, y) = (p % W, p / W);
            ((x * (3 + c) + y * 7 + (x * y) % 29) % 256) as u8
        })
        .collect()
}

fn patch(h: usize, w: usize) -> ImageBuf<u8> {
    ImageBuf {
        width: w,
        height: h,
        channels: 3,
        data: (0..h * w * 3)
            .map(|i| ((i * 37 + i / 11) % 256) as u8)
            .collect(),
    }
}

/// A 38-channel spectrum of plausible magnitudes.
fn spectrum(fft: &mut Fft2, seed: usize) -> Vec<C32> {
    let [h, w] = fft.size();
    let bins = fft.spectrum_len();
    let mut out = vec![C32::default(); CHANNELS * bins];
    for (d, o) in out.chunks_exact_mut(bins).enumerate() {
        let plane: Vec<f32> = (0..h * w)
            .map(|i| (((i * 13 + d * 7 + seed) % 101) as f32 - 50.0) / 50.0)
            .collect();
        fft.forward(&plane, o);
    }
    out
}

mod subwindow {
    use super::*;

    #[divan::bench]
    fn search_patch_391x555_to_126x179(b: Bencher) {
        let data = frame_data();
        let f = Frame::rgb(&data, W, H).unwrap();
        let (mut out, mut r) = (ImageBuf::default(), Resizer::new());
        b.bench_local(|| get_subwindow(&f, POS, NORM_BG, BG, &mut out, &mut r));
    }

    #[divan::bench]
    fn context_patch_1173x1665_to_378x537(b: Bencher) {
        let data = frame_data();
        let f = Frame::rgb(&data, W, H).unwrap();
        let (mut out, mut r) = (ImageBuf::default(), Resizer::new());
        b.bench_local(|| get_subwindow(&f, POS, NORM_CT, CT, &mut out, &mut r));
    }

    #[divan::bench]
    fn scale_sample_155x319_to_15x32(b: Bencher) {
        let data = frame_data();
        let f = Frame::rgb(&data, W, H).unwrap();
        let (mut out, mut r) = (ImageBuf::default(), Resizer::new());
        b.bench_local(|| get_scale_subwindow(&f, POS, SCALE_MODEL, TARGET, &mut out, &mut r));
    }
}

mod features {
    use super::*;

    #[divan::bench]
    fn fhog_124x176_cell4(b: Bencher) {
        let img = patch(4 * CF[0], 4 * CF[1]);
        let (mut f, mut out) = (Fhog::new(), Vec::new());
        b.bench_local(|| f.compute(&img, 4, 27, &mut out));
    }

    /// Boat1's first search patch at 4·cf (fixtures/frame1, the reference's fHOG input): real
    /// content, whose smooth areas put runs of equal bins down the columns (the synthetic
    /// patches above are noise). The shared data must be present.
    fn boat1_patch() -> ImageBuf<u8> {
        let (data, shape) = amcf_testdata::fixture_u8("frame1/f1_im_patch_bg_4cf")
            .expect("fixtures/frame1/f1_im_patch_bg_4cf (set AMCF_SHARED)");
        ImageBuf {
            height: shape[0],
            width: shape[1],
            channels: shape[2],
            data,
        }
    }

    #[divan::bench]
    fn fhog_boat1_patch_124x176_cell4(b: Bencher) {
        let img = boat1_patch();
        let (mut f, mut out) = (Fhog::new(), Vec::new());
        b.bench_local(|| f.compute(&img, 4, 27, &mut out));
    }

    #[divan::bench]
    fn fhog_boat1_crop_15x32(b: Bencher) {
        // A scale-sample-sized crop of the same patch (rows 72..104, columns 54..69).
        let p = boat1_patch();
        let (h, w) = (SCALE_MODEL[0], SCALE_MODEL[1]);
        let data = (0..h)
            .flat_map(|y| {
                p.data[((72 + y) * p.width + 54) * 3..][..w * 3]
                    .iter()
                    .copied()
            })
            .collect();
        let img = ImageBuf {
            height: h,
            width: w,
            channels: 3,
            data,
        };
        let (mut f, mut out) = (Fhog::new(), Vec::new());
        b.bench_local(|| f.compute(&img, 4, 31, &mut out));
    }

    #[divan::bench]
    fn fhog_scale_sample_15x32(b: Bencher) {
        let img = patch(SCALE_MODEL[0], SCALE_MODEL[1]);
        let (mut f, mut out) = (Fhog::new(), Vec::new());
        b.bench_local(|| f.compute(&img, 4, 31, &mut out));
    }

    #[divan::bench]
    fn color_names_31x44(b: Bencher) {
        let img = patch(CF[0], CF[1]);
        let mut out = vec![0.0; 10 * CF[0] * CF[1]];
        b.bench_local(|| color_names(&img, &mut out));
    }

    #[divan::bench]
    fn feature_map_38ch_from_126x179(b: Bencher) {
        let img = patch(NORM_BG[0], NORM_BG[1]);
        let mut fx = FeatureExtractor::new();
        let mut out = vec![0.0; CHANNELS * CF[0] * CF[1]];
        b.bench_local(|| fx.extract(&img, CF, &mut out));
    }
}

mod fft {
    use super::*;

    #[divan::bench(args = [[44, 31], [37, 37]])]
    fn forward_38_channels(b: Bencher, size: [usize; 2]) {
        let mut fft = Fft2::new(size);
        let plane: Vec<f32> = (0..size[0] * size[1]).map(|i| (i % 17) as f32).collect();
        let mut out = vec![C32::default(); fft.spectrum_len()];
        b.bench_local(|| {
            for _ in 0..CHANNELS {
                fft.forward(black_box(&plane), &mut out);
            }
        });
    }

    #[divan::bench(args = [[44, 31], [37, 37]])]
    fn inverse_1_plane(b: Bencher, size: [usize; 2]) {
        let mut fft = Fft2::new(size);
        let spec = spectrum(&mut fft, 1);
        let mut out = vec![0.0; size[0] * size[1]];
        b.bench_local(|| fft.inverse(black_box(&spec[..fft.spectrum_len()]), &mut out));
    }
}

mod filter {
    use super::*;

    fn setup() -> (Fft2, CorrelationFilter, Vec<C32>, Vec<C32>) {
        let mut fft = Fft2::new(CF);
        let bins = fft.spectrum_len();
        let x = spectrum(&mut fft, 3);
        let mut yc = vec![C32::default(); bins];
        fft.forward(&gaussian_response(CF, 0.63, 1.0), &mut yc);
        let mut f = CorrelationFilter::new(CHANNELS, bins);
        f.learn(&x, &yc, None, None, None);
        (fft, f, x, yc)
    }

    #[divan::bench]
    fn learning_eqs_8_9(b: Bencher) {
        let (fft, mut f, x, yc) = setup();
        let bins = fft.spectrum_len();
        let extra_num = vec![C32::new(0.1, 0.0); CHANNELS * bins];
        let extra_den = vec![0.5f32; bins];
        b.bench_local(|| f.learn(&x, &yc, Some(&extra_num), Some(&extra_den), Some(0.02)));
    }

    #[divan::bench]
    fn detection_eq_11_with_inverse_fft(b: Bencher) {
        let (mut fft, f, x, _) = setup();
        let weights = vec![1.0 / CHANNELS as f32; CHANNELS];
        let mut spec = vec![C32::default(); fft.spectrum_len()];
        let mut plane = vec![0.0; CF[0] * CF[1]];
        b.bench_local(|| {
            f.response_spectrum(&x, &weights, 1e-4, &mut spec);
            fft.inverse(&spec, &mut plane);
        });
    }

    #[divan::bench]
    fn channel_weights_eq_10(b: Bencher) {
        let (mut fft, f, x, _) = setup();
        let mut spec = vec![C32::default(); fft.spectrum_len()];
        let mut plane = vec![0.0; CF[0] * CF[1]];
        let mut peaks = vec![0.0; CHANNELS];
        let mut w = ChannelWeights::new(CHANNELS);
        b.bench_local(|| {
            f.channel_peaks(&x, 1e-4, &mut fft, &mut spec, &mut plane, &mut peaks);
            w.update(&peaks, 0.026);
        });
    }
}

#[divan::bench]
fn phash_126x179(b: Bencher) {
    let img = patch(NORM_BG[0], NORM_BG[1]);
    let mut h = PerceptualHash::new(NORM_BG[0], NORM_BG[1], 32);
    let mut bits = Vec::new();
    b.bench_local(|| h.hash(&img, &mut bits));
}

mod colour {
    use super::*;

    #[divan::bench]
    fn learn(b: Bencher) {
        let img = patch(NORM_BG[0], NORM_BG[1]);
        let (mut m, mut r) = (ColourModel::new(), Resizer::new());
        m.learn(&img, BG, [255, 91], TARGET, None, &mut r);
        b.bench_local(|| m.learn(&img, BG, [255, 91], TARGET, Some(0.04), &mut r));
    }

    #[divan::bench]
    fn response(b: Bencher) {
        let img = patch(NORM_BG[0], NORM_BG[1]);
        let (mut m, mut r) = (ColourModel::new(), Resizer::new());
        m.learn(&img, BG, [255, 91], TARGET, None, &mut r);
        let pwp = patch(121, 68);
        let (mut out, mut scratch) = (Vec::new(), ColourScratch::new());
        b.bench_local(|| m.response(&pwp, [103, 50], &mut out, &mut scratch));
    }
}

mod scale_filter {
    use super::*;

    fn filter() -> ScaleFilter {
        ScaleFilter::new(&Params::default(), TARGET, SCALE_MODEL, BG, [H, W])
    }

    #[divan::bench(sample_count = 20)]
    fn detect_51_scales(b: Bencher) {
        let data = frame_data();
        let f = Frame::rgb(&data, W, H).unwrap();
        let mut s = filter();
        s.learn(&f, POS, 1.0);
        b.bench_local(|| {
            black_box(s.detect(&f, POS, 1.0).0);
        });
    }

    #[divan::bench(sample_count = 20)]
    fn learn_51_scales(b: Bencher) {
        let data = frame_data();
        let f = Frame::rgb(&data, W, H).unwrap();
        let mut s = filter();
        s.learn(&f, POS, 1.0);
        b.bench_local(|| s.learn(&f, POS, 1.0));
    }
}

/// The whole frame (`update`) on a static textured frame: detection and training.
#[divan::bench(sample_count = 20)]
fn tracker_update_boat1_geometry(b: Bencher) {
    let data = frame_data();
    let f = Frame::rgb(&data, W, H).unwrap();
    let mut t = Tracker::new(Params::preset(Preset::Uav123)).unwrap();
    t.init(&f, BBox::new(392.0, 327.0, 155.0, 319.0)).unwrap();
    b.bench_local(|| t.update(&f).unwrap());
}
