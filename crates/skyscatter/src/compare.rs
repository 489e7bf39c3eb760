//! Image comparison for tests of one renderer against another (the GPU against the CPU
//! reference, the sky-view path against the march): PSNR of the sRGB pictures and the mean
//! relative error of the linear radiance over the pixels that matter. A failing comparison writes
//! the actual, expected and difference images so the failure can be looked at.

use crate::render::ToneMap;
use std::path::Path;

/// The outcome of comparing two linear RGB images.
#[derive(Clone, Copy, Debug)]
pub struct ImageDifference {
    /// PSNR of the tone-mapped 8-bit sRGB pictures. units: dB.
    pub psnr_db: f64,
    /// Mean over pixels whose expected luminance-like value (channel mean) exceeds
    /// `bright_fraction` of the image's maximum, of |actual − expected| / expected per channel.
    pub mean_relative_error: f64,
    /// How many pixels entered the mean.
    pub bright_pixels: usize,
}

/// Compare `actual` with `expected` (same size, linear radiance), tone-mapped with `tone_map`
/// for the PSNR. `bright_fraction` keeps a mostly dark frame from passing by its darkness.
pub fn compare_images(
    actual: &[[f32; 3]],
    expected: &[[f32; 3]],
    tone_map: ToneMap,
    bright_fraction: f64,
) -> ImageDifference {
    assert_eq!(actual.len(), expected.len(), "images differ in size");
    let mut se = 0.0;
    for (a, e) in actual.iter().zip(expected) {
        let (ta, te) = (tone_map.apply(*a), tone_map.apply(*e));
        for c in 0..3 {
            let d = ta[c] as f64 - te[c] as f64;
            se += d * d;
        }
    }
    let mse = se / (3 * actual.len()) as f64;
    let psnr_db = if mse == 0.0 { f64::INFINITY } else { 10.0 * (255.0f64 * 255.0 / mse).log10() };
    let level = |p: &[f32; 3]| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0;
    let max = expected.iter().map(level).fold(0.0, f64::max);
    let threshold = bright_fraction * max;
    let mut sum = 0.0;
    let mut n = 0usize;
    for (a, e) in actual.iter().zip(expected) {
        if level(e) > threshold {
            for c in 0..3 {
                // A channel far below the pixel's level (deep red twilight's blue) would make
                // relative error meaningless; measure it against the pixel's level instead.
                let denom = (e[c] as f64).max(0.05 * level(e));
                sum += (a[c] as f64 - e[c] as f64).abs() / denom;
            }
            n += 1;
        }
    }
    ImageDifference { psnr_db, mean_relative_error: if n > 0 { sum / (3 * n) as f64 } else { 0.0 }, bright_pixels: n }
}

/// Write actual, expected and a difference image (|a − e| scaled to be visible) as PNGs in `dir`
/// named `<name>-actual.png` etc. Returns the paths written.
pub fn write_failure_images(
    dir: &Path,
    name: &str,
    width: u32,
    height: u32,
    actual: &[[f32; 3]],
    expected: &[[f32; 3]],
    tone_map: ToneMap,
) -> Vec<std::path::PathBuf> {
    let _ = std::fs::create_dir_all(dir);
    let encode = |img: &[[f32; 3]]| img.iter().flat_map(|p| tone_map.apply(*p)).collect::<Vec<u8>>();
    let diff: Vec<u8> = actual
        .iter()
        .zip(expected)
        .flat_map(|(a, e)| {
            let (ta, te) = (tone_map.apply(*a), tone_map.apply(*e));
            // ×8 so a 1/32 difference is visible as mid-grey.
            (0..3).map(move |c| ((ta[c] as i32 - te[c] as i32).unsigned_abs() * 8).min(255) as u8)
        })
        .collect();
    let mut paths = Vec::new();
    for (suffix, data) in [("actual", encode(actual)), ("expected", encode(expected)), ("difference", diff)] {
        let p = dir.join(format!("{name}-{suffix}.png"));
        if image::save_buffer(&p, &data, width, height, image::ColorType::Rgb8).is_ok() {
            paths.push(p);
        }
    }
    paths
}
