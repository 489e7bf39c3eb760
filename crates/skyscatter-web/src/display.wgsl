// Display mapping of the renderer's linear radiance to the canvas: the core's `ToneMap::apply`
// (`render.rs`), white balance by the sun's colour, exposure, 1 − e^(−x), then the sRGB curve,
// so that the viewer shows what `skyscatter render` writes to a PNG.

alias Spectrum = vec3<f32>;

struct ToneMap {
    white_point: vec4<f32>,  // the sun's colour, mean 1; 1 for a spectral picture (xyz)
    exposure: vec4<f32>,     // EXPOSURE_AT_0_EV · 2^EV, or photometric (x)
}

@group(0) @binding(0) var radiance: texture_2d<f32>;
@group(0) @binding(1) var<uniform> tone_map: ToneMap;

// One triangle covering the screen.
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return vec4<f32>(xy, 0.0, 1.0);
}

fn srgb_encode(linear: Spectrum) -> Spectrum {
    return select(1.055 * pow(linear, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * linear, linear <= vec3<f32>(0.0031308));
}

fn apply_tone_map(l: Spectrum) -> Spectrum {
    let x = max(l / tone_map.white_point.xyz * tone_map.exposure.x, vec3<f32>(0.0));
    return srgb_encode(1.0 - exp(-x));
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    // The radiance texture has the canvas's size: one texel per fragment.
    let l = textureLoad(radiance, vec2<u32>(position.xy), 0).xyz;
    return vec4<f32>(apply_tone_map(l), 1.0);
}
