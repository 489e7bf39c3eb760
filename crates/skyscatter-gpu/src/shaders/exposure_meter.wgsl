// Automatic exposure (the core's `ToneMap::metered`): the picture's log-average luminance over
// `METERING_GRID`, exp(mean ln Y) of the white-balanced radiance with black samples left out,
// given the curve's input `AUTO_EXPOSURE_KEY`. One workgroup: a few dozen samples an invocation.
// The result goes into the caller's tone map (exposure.x), which the display passes then read;
// with no lit sample it is the fixed exposure (exposure.z).

var<workgroup> log_sum: array<f32, WORKGROUP_SIZE_1D>;
var<workgroup> lit_count: array<f32, WORKGROUP_SIZE_1D>;

/// `metering_coordinate`: the pixel of metering sample k of n across `size` pixels.
fn metering_coordinate(k: u32, n: u32, size: u32) -> u32 {
    return min(((2u * k + 1u) * size) / (2u * n), size - 1u);
}

/// The pixel of metering sample s (row by row over the grid) of a `size` picture.
fn metering_pixel(s: u32, size: vec2<u32>) -> vec2<u32> {
    return vec2<u32>(
        metering_coordinate(s % METERING_GRID_X, METERING_GRID_X, size.x),
        metering_coordinate(s / METERING_GRID_X, METERING_GRID_Y, size.y),
    );
}

/// ln Y of radiance `l`, Y its white-balanced Rec. 709 luminance; `lit` false for black.
struct LogLuminance {
    value: f32,
    lit: bool,
}

fn log_luminance(l: Spectrum) -> LogLuminance {
    let weights = vec3<f32>(REC709_LUMINANCE[0], REC709_LUMINANCE[1], REC709_LUMINANCE[2]);
    let y = dot(l / tone_map_out.white_point.xyz, weights);
    return LogLuminance(log(max(y, 1e-37)), y > 0.0);
}

/// Sum invocation k's `sum` of logarithms over `count` lit samples with the rest of the
/// workgroup's, and write the metered exposure.
fn finish_metering(k: u32, sum: f32, count: f32) {
    log_sum[k] = sum;
    lit_count[k] = count;
    for (var stride = WORKGROUP_SIZE_1D / 2u; stride > 0u; stride /= 2u) {
        workgroupBarrier();
        if (k < stride) {
            log_sum[k] += log_sum[k + stride];
            lit_count[k] += lit_count[k + stride];
        }
    }
    workgroupBarrier();
    if (k == 0u) {
        var exposure = tone_map_out.exposure.z;
        if (lit_count[0] > 0.0) {
            exposure = AUTO_EXPOSURE_KEY / exp(log_sum[0] / lit_count[0]);
        }
        tone_map_out.exposure.x = exposure;
    }
}
