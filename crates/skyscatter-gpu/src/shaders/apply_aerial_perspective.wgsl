// Pass: aerial perspective over a caller's colour and depth buffers: colour · T + L, with T and
// L from the froxels at each pixel's distance. Pixels at the far plane (the sky) pass through.

/// Distance along the view ray of a depth-buffer value, for a perspective projection with the
/// camera's field of view.
fn view_distance_from_depth(depth: f32, dir: Direction) -> Length {
    let p = scene.depth;
    var z: f32;
    if (p.reversed != 0u) {
        z = p.near * p.far / (p.near + depth * (p.far - p.near));
        if (p.far > 3.0e38) {
            z = p.near / depth;
        }
    } else {
        z = p.near * p.far / (p.far - depth * (p.far - p.near));
        if (p.far > 3.0e38) {
            z = p.near / (1.0 - depth);
        }
    }
    return z / max(dot(dir, scene.camera.forward.xyz), 1e-6);
}

/// Where slice k ends: D ((k + 1)/N)²; slice −1 is the camera. units: m.
fn slice_distance(k: i32, max_distance: Length) -> Length {
    let x = f32(k + 1) / f32(AERIAL_PERSPECTIVE_SIZE);
    return max_distance * x * x;
}

/// One froxel; slice −1 is the camera itself (no light gathered, nothing lost).
fn load_froxel(x: u32, y: u32, k: i32) -> array<Spectrum, 2> {
    if (k < 0) {
        return array<Spectrum, 2>(Spectrum(0.0), Spectrum(1.0));
    }
    let c = vec3<u32>(x, y, u32(k));
    return array<Spectrum, 2>(textureLoad(aerial_inscattering, c, 0).xyz, textureLoad(aerial_transmittance, c, 0).xyz);
}

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn apply_aerial_perspective(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(color_in);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let color = textureLoad(color_in, id.xy, 0);
    let depth = textureLoad(depth_in, id.xy, 0);
    let far_plane = select(1.0, 0.0, scene.depth.reversed != 0u);
    if (depth == far_plane) {
        textureStore(color_out, id.xy, color);
        return;
    }
    let u = (f32(id.x) + 0.5) / f32(size.x);
    let v = (f32(id.y) + 0.5) / f32(size.y);
    let dir = camera_ray_uv(u, v).xyz;
    let distance = view_distance_from_depth(depth, dir);
    let n = AERIAL_PERSPECTIVE_SIZE;
    // Trilinear by hand (Rgba32Float need not be filterable).
    let fx = clamp(u * f32(n) - 0.5, 0.0, f32(n - 1u));
    let fy = clamp(v * f32(n) - 0.5, 0.0, f32(n - 1u));
    // The two slices bracketing the distance (slice k ends at D ((k + 1)/N)², slice −1 is the
    // camera), each read bilinearly, and between them the slab taken as uniform: T falls
    // exponentially from T₀ to T₁ and L gains (L₁ − L₀) in proportion to the light the slab has
    // scattered so far, (1 − q^w)/(1 − q) with q = T₁/T₀ and w the share of the slab's length.
    // Interpolated linearly in the slice coordinate instead (∝ √d), L was 13 % off between the
    // first slices; linearly in distance, 1.7 % (`tests/aerial_perspective.rs`).
    let max_distance = scene.depth.aerial_perspective_distance;
    let d = clamp(distance, 0.0, max_distance);
    let fz = clamp(sqrt(d / max_distance) * f32(n) - 1.0, -1.0, f32(n - 1u));
    let x0 = u32(floor(fx));
    let y0 = u32(floor(fy));
    let z0 = min(i32(floor(fz)), i32(n) - 2);
    let x1 = min(x0 + 1u, n - 1u);
    let y1 = min(y0 + 1u, n - 1u);
    let wx = fx - f32(x0);
    let wy = fy - f32(y0);
    let d0 = slice_distance(z0, max_distance);
    let w = clamp((d - d0) / (slice_distance(z0 + 1, max_distance) - d0), 0.0, 1.0);
    var near_slice = array<Spectrum, 2>(Spectrum(0.0), Spectrum(0.0));
    var far_slice = array<Spectrum, 2>(Spectrum(0.0), Spectrum(0.0));
    for (var corner = 0u; corner < 4u; corner++) {
        let cx = select(x0, x1, (corner & 1u) != 0u);
        let cy = select(y0, y1, (corner & 2u) != 0u);
        let wc = select(1.0 - wx, wx, (corner & 1u) != 0u) * select(1.0 - wy, wy, (corner & 2u) != 0u);
        let a = load_froxel(cx, cy, z0);
        let b = load_froxel(cx, cy, z0 + 1);
        near_slice[0] += a[0] * wc;
        near_slice[1] += a[1] * wc;
        far_slice[0] += b[0] * wc;
        far_slice[1] += b[1] * wc;
    }
    let q = clamp(far_slice[1] / max(near_slice[1], Spectrum(1e-30)), Spectrum(1e-30), Spectrum(1.0));
    let q_w = pow(q, Spectrum(w));
    // (1 − q^w)/(1 − q) → w as the slab thins (q → 1).
    let scattered = select((Spectrum(1.0) - q_w) / max(Spectrum(1.0) - q, Spectrum(1e-30)), Spectrum(w),
        Spectrum(1.0) - q < Spectrum(1e-4));
    let t = near_slice[1] * q_w;
    let l = near_slice[0] + (far_slice[0] - near_slice[0]) * scattered;
    textureStore(color_out, id.xy, vec4<f32>(color.xyz * t + l, color.w));
}
