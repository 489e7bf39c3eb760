// Spectral accumulation: one dispatch per batch of three wavelengths adds the batch's radiance,
// weighted into CIE XYZ (cd m⁻²), to a per-pixel sum; the last batch's dispatch also writes the
// sum as linear sRGB for the display pass. The same sums as the CPU's `SpectralRenderer`.
//
// `XYZ_TO_SRGB` and `HALF_MAX` come before this text, generated from the Rust values
// (`spectral_wgsl.rs`).

struct Batch {
    // Column k: the XYZ weight of the batch's channel k (K_m x̄ Δλ, …); zero for a wavelength
    // that pads the last batch, so that it counts once.
    xyz_from_channels: array<vec4<f32>, 3>,
    // width, height, first (1: start a new sum), last (1: write sRGB).
    size: vec4<u32>,
}

@group(0) @binding(0) var batch_radiance: texture_2d<f32>;
@group(0) @binding(1) var<storage, read_write> xyz_sum: array<vec4<f32>>;
@group(0) @binding(2) var<uniform> batch: Batch;
@group(0) @binding(3) var srgb: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn accumulate(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= batch.size.x || id.y >= batch.size.y {
        return;
    }
    let l = textureLoad(batch_radiance, id.xy, 0).xyz;
    let i = id.y * batch.size.x + id.x;
    let w = batch.xyz_from_channels;
    var xyz = w[0].xyz * l.x + w[1].xyz * l.y + w[2].xyz * l.z;
    if batch.size.z == 0u {
        xyz += xyz_sum[i].xyz;
    }
    xyz_sum[i] = vec4<f32>(xyz, 0.0);
    if batch.size.w != 0u {
        // The sun's disc exceeds half floats in cd m⁻²; clamped, it still saturates the tone map.
        let rgb = clamp(XYZ_TO_SRGB * xyz, vec3<f32>(-HALF_MAX), vec3<f32>(HALF_MAX));
        textureStore(srgb, id.xy, vec4<f32>(rgb, 1.0));
    }
}
