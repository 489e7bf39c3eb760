// The core's `ToneMap` (render.rs) for a display target: night vision (`ToneMap::seen`), white
// balance by the sun's colour, exposure, 1 − e^(−x), then the sRGB curve (`ToneMap::apply`), so
// that a display target shows what `skyscatter render` writes to a PNG. The web viewer's display
// and lit-sphere passes include this file too.

/// `uniforms::ToneMap`: white_point.xyz the sun's colour with mean 1 (1 for a photometric
/// picture); exposure.x the curve's input per unit radiance, metered into it by
/// `exposure_meter.wgsl` where exposure.y is 1 (automatic exposure), z the fixed exposure.
/// Night vision (`night_vision.rs`): the rows of the pixel's XYZ matrix `to_xyz`; rod_colour.xyz
/// the pixel value of unit scotopic luminance in the rod image (`rod_colour` of the white scale);
/// night_vision.x the rod image's share 1 − m, settled by the meter where night_vision.y is 1
/// (`NightVision::Auto`; 2 is `On`, 0 `Off`); z the angle between pixels (degrees), w the rod
/// image's blur σ in pixels (0: none), both for the meter to settle (`ToneMap::adapted`).
struct ToneMap {
    white_point: vec4<f32>,
    exposure: vec4<f32>,
    to_xyz: array<vec4<f32>, 3>,
    rod_colour: vec4<f32>,
    night_vision: vec4<f32>,
}

/// The sRGB opto-electronic transfer function (IEC 61966-2-1), `srgb_encode`.
fn srgb_encode(linear: vec3<f32>) -> vec3<f32> {
    return select(1.055 * pow(linear, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * linear, linear <= vec3<f32>(0.0031308));
}

/// Linear radiance `l` to display values in [0, 1]: `white_point` is the sun's colour with mean
/// 1 (1 for a photometric picture), `exposure` the curve's input per unit radiance.
fn tone_mapped(l: vec3<f32>, white_point: vec3<f32>, exposure: f32) -> vec3<f32> {
    return srgb_encode(tone_curve(l, white_point, exposure));
}

/// `tone_mapped` before the sRGB curve: the linear value an sRGB target (`*-srgb` formats)
/// encodes as it stores it, in the output merger.
fn tone_curve(l: vec3<f32>, white_point: vec3<f32>, exposure: f32) -> vec3<f32> {
    let x = max(l / white_point * exposure, vec3<f32>(0.0));
    return 1.0 - exp(-x);
}

/// `l` as the eye sees it and then through the display curve (`ToneMap::apply`).
fn displayed(l: vec3<f32>, t: ToneMap) -> vec3<f32> {
    return tone_mapped(seen(l, t), t.white_point.xyz, t.exposure.x);
}

/// `night_vision::apply` of a matrix given by its rows (xyz).
fn apply_rows(rows: array<vec4<f32>, 3>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(rows[0].xyz, v), dot(rows[1].xyz, v), dot(rows[2].xyz, v));
}

/// `night_vision::scotopic_luminance`: Larson et al. 1997's fit from XYZ; 0 for black.
fn scotopic_luminance(xyz: vec3<f32>) -> f32 {
    if (xyz.x <= 0.0 || xyz.y <= 0.0) {
        return 0.0;
    }
    return max(xyz.y * (1.33 * (1.0 + (xyz.y + xyz.z) / xyz.x) - 1.68), 0.0);
}

/// `ToneMap::seen`: (1 − w) the pixel plus w its rod image (its scotopic luminance in the rod
/// colour), w = night_vision.x.
fn seen(l: vec3<f32>, t: ToneMap) -> vec3<f32> {
    if (t.night_vision.x <= 0.0) {
        return l;
    }
    return seen_with_rods(l, t, scotopic_luminance(apply_rows(t.to_xyz, l)));
}

/// `seen` with the rod image's scotopic luminance `rod` given (blurred: `rod_blur.wgsl`).
fn seen_with_rods(l: vec3<f32>, t: ToneMap, rod: f32) -> vec3<f32> {
    let w = t.night_vision.x;
    return l * (1.0 - w) + t.rod_colour.xyz * (rod * w);
}

/// `displayed` of a pixel whose blurred rod image the display pass read (`blurred_rod`: the
/// meter set a blur, `ToneMap::seen_picture`).
fn displayed_at(l: vec3<f32>, t: ToneMap, blurred_rod: f32) -> vec3<f32> {
    return tone_mapped(seen_with_rods(l, t, blurred_rod), t.white_point.xyz, t.exposure.x);
}
