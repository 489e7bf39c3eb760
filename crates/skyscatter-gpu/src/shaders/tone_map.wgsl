// The core's `ToneMap::apply` (render.rs): white balance by the sun's colour, exposure,
// 1 − e^(−x), then the sRGB curve, so that a display target shows what `skyscatter render` writes
// to a PNG. The web viewer's display pass includes this file too.

/// The sRGB opto-electronic transfer function (IEC 61966-2-1), `srgb_encode`.
fn srgb_encode(linear: vec3<f32>) -> vec3<f32> {
    return select(1.055 * pow(linear, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * linear, linear <= vec3<f32>(0.0031308));
}

/// Linear radiance `l` to display values in [0, 1]: `white_point` is the sun's colour with mean
/// 1 (1 for a photometric picture), `exposure` the curve's input per unit radiance.
fn tone_mapped(l: vec3<f32>, white_point: vec3<f32>, exposure: f32) -> vec3<f32> {
    let x = max(l / white_point * exposure, vec3<f32>(0.0));
    return srgb_encode(1.0 - exp(-x));
}
