// Display mapping of the renderer's linear radiance (or a spectral picture) to the canvas by the
// renderer's `tone_mapped` (skyscatter-gpu `tone_map.wgsl`, prepended by `display_source`): the
// core's `ToneMap::apply`, so that the viewer shows what `skyscatter render` writes to a PNG.

alias Spectrum = vec3<f32>;

struct ToneMap {
    white_point: vec4<f32>,  // the sun's colour, mean 1; 1 for a spectral picture (xyz)
    exposure: vec4<f32>,     // EXPOSURE_AT_0_EV · 2^EV, or photometric (x)
}

@group(0) @binding(0) var radiance: texture_2d<f32>;
@group(0) @binding(1) var<uniform> tone_map: ToneMap;

// The vertex stage is the renderer's `full_screen_triangle` (full_screen.wgsl).

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    // The radiance texture has the canvas's size: one texel per fragment.
    let l = textureLoad(radiance, vec2<u32>(position.xy), 0).xyz;
    return vec4<f32>(tone_mapped(l, tone_map.white_point.xyz, tone_map.exposure.x), 1.0);
}
