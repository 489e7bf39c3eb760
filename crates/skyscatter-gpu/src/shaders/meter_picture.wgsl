// Pass: automatic exposure of a picture already drawn (the march's, a spectral one), read from
// `color_in`, before the display pass maps it.

@compute @workgroup_size(WORKGROUP_SIZE_1D, 1, 1)
fn meter_picture(@builtin(local_invocation_index) k: u32) {
    let size = textureDimensions(color_in);
    var sum = 0.0;
    var count = 0.0;
    for (var s = k; s < METERING_GRID_X * METERING_GRID_Y; s += WORKGROUP_SIZE_1D) {
        let y = log_luminance(textureLoad(color_in, metering_pixel(s, size), 0).xyz);
        if (y.lit) {
            sum += y.value;
            count += 1.0;
        }
    }
    finish_metering(k, sum, count);
}
