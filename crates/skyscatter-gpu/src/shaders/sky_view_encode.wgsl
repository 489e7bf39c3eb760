// Pass: the sky-view table (f32 radiance, `sky_view_lut.wgsl`) into its filterable texture: f32
// where the device filters it, else half floats (`bindings::sky_view_lut_format`; the scaling
// below is exact in f32, so one pass serves both). Half floats hold 6·10⁻⁵ … 6·10⁴ at full
// precision, the sky 10⁻⁸ … 10 W m⁻² sr⁻¹ nm⁻¹ (a moonlit night to a sunlit aureole; twilight
// spans the decades between in one frame): the table is stored times 2^−e, e the one exponent
// that puts its brightest channel in (2^(P−1), 2^P], P = SKY_VIEW_PEAK_EXPONENT, with e in
// alpha. A texel 2^26 below the peak still keeps every bit; `sample_sky_view` multiplies by 2^e.
// One workgroup: the table's 41,472 texels are a few hundred loads per invocation.

/// log2 of the stored peak: 2¹² leaves a factor 16 below half floats' largest value.
const SKY_VIEW_PEAK_EXPONENT: f32 = 12.0;

var<workgroup> peak_of: array<f32, WORKGROUP_SIZE_1D>;

@compute @workgroup_size(WORKGROUP_SIZE_1D, 1, 1)
fn encode_sky_view_lut(@builtin(local_invocation_index) k: u32) {
    let size = sky_view_size(scene.sky_view.light_side.w != 0.0);
    let n = size.x * size.y;
    var peak = 0.0;
    for (var i = k; i < n; i += WORKGROUP_SIZE_1D) {
        let l = textureLoad(sky_view_radiance, vec2<u32>(i % size.x, i / size.x), 0).xyz;
        peak = max(peak, max(l.x, max(l.y, l.z)));
    }
    peak_of[k] = peak;
    for (var stride = WORKGROUP_SIZE_1D / 2u; stride > 0u; stride /= 2u) {
        workgroupBarrier();
        if (k < stride) {
            peak_of[k] = max(peak_of[k], peak_of[k + stride]);
        }
    }
    let table_peak = workgroupUniformLoad(&peak_of[0]);
    // A black table (no light reaches the air) keeps e = 0.
    var e = 0.0;
    if (table_peak > 0.0) {
        e = ceil(log2(table_peak)) - SKY_VIEW_PEAK_EXPONENT;
    }
    let scale = exp2(-e);
    for (var i = k; i < n; i += WORKGROUP_SIZE_1D) {
        let texel = vec2<u32>(i % size.x, i / size.x);
        let l = textureLoad(sky_view_radiance, texel, 0).xyz;
        textureStore(sky_view_lut_out, texel, vec4<f32>(l * scale, e));
    }
}
