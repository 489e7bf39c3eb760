// Cube maps for engines (mirrors environment_map.rs): Vulkan's face table, texel solid angles,
// the GGX distribution and the Hammersley set of the split-sum prefilter.

/// The unit cube direction through (u, v) ∈ [−1, 1]² of `face` (KTX/Vulkan order +X, −X, +Y,
/// −Y, +Z, −Z; u across, v down): the inverse of Vulkan's face selection.
fn face_direction(face: u32, u: f32, v: f32) -> Direction {
    var d: Direction;
    switch face {
        case 0u: { d = Direction(1.0, -v, -u); }
        case 1u: { d = Direction(-1.0, -v, u); }
        case 2u: { d = Direction(u, 1.0, v); }
        case 3u: { d = Direction(u, -1.0, -v); }
        case 4u: { d = Direction(u, -v, 1.0); }
        default: { d = Direction(-u, -v, -1.0); }
    }
    return normalize(d);
}

/// The centre of texel `xy` of a `size`² face as (u, v).
fn texel_uv(size: u32, xy: vec2<u32>) -> vec2<f32> {
    return 2.0 * (vec2<f32>(xy) + 0.5) / f32(size) - 1.0;
}

/// Solid angle of texel `xy` of a `size`² face (`texel_solid_angle`). units: sr.
fn texel_solid_angle(size: u32, xy: vec2<u32>) -> f32 {
    let s = 2.0 / f32(size);
    let a = vec2<f32>(xy) * s - 1.0;
    let b = a + s;
    return projected_area(b.x, b.y) - projected_area(a.x, b.y) - projected_area(b.x, a.y) + projected_area(a.x, a.y);
}

fn projected_area(u: f32, v: f32) -> f32 {
    return atan(u * v / sqrt(1.0 + u * u + v * v));
}

/// The observer's direction (x east, y north, z up) of cube direction `c` (`CubeUp::world_from_cube`).
fn world_from_cube(c: Direction, up_z: u32) -> Direction {
    if (up_z != 0u) {
        return c;
    }
    return Direction(c.x, c.z, c.y);
}

/// GGX normal distribution D(n·h) for α. units: sr⁻¹.
fn ggx_d(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

/// Van der Corput radical inverse in base 2.
fn radical_inverse(k: u32) -> f32 {
    return f32(reverseBits(k)) * 2.3283064365386963e-10;
}
