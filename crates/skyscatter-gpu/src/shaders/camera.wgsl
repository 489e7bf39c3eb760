// Camera rays (mirrors `CameraRig::ray` in render.rs).

/// The direction through pixel (i, j)'s centre; w = 0 outside a fisheye's circle.
fn camera_ray(i: u32, j: u32) -> vec4<f32> {
    let c = &scene.camera;
    return camera_ray_uv((f32(i) + 0.5) / f32(c.width), (f32(j) + 0.5) / f32(c.height));
}

/// The direction through image coordinates (u, v) ∈ [0, 1]² (v down), for the froxels and for
/// a caller's buffers of another size.
fn camera_ray_uv(u: f32, v: f32) -> vec4<f32> {
    let c = &scene.camera;
    let w = f32(c.width);
    let h = f32(c.height);
    let fov = c.forward.w;
    switch CAMERA_MODEL {
        case CAMERA_FISHEYE: {
            let half = 0.5 * min(w, h);
            let dx = (u - 0.5) * w / half;
            let dy = (0.5 - v) * h / half;
            let rho = sqrt(dx * dx + dy * dy);
            if (rho > 1.0) {
                return vec4<f32>(0.0);
            }
            let theta = rho * 0.5 * fov;
            var cp = 1.0;
            var sp = 0.0;
            if (rho > 0.0) {
                cp = dx / rho;
                sp = dy / rho;
            }
            return vec4<f32>(c.forward.xyz * cos(theta) + (c.right.xyz * cp + c.up.xyz * sp) * sin(theta), 1.0);
        }
        case CAMERA_EQUIRECT: {
            let azimuth = (u - 0.5) * 2.0 * PI;
            let elevation = 0.5 * PI - v * PI;
            return vec4<f32>(sin(azimuth) * cos(elevation), cos(azimuth) * cos(elevation), sin(elevation), 1.0);
        }
        default: {
            let tan_half = tan(0.5 * fov);
            let x = (2.0 * u - 1.0) * tan_half;
            let y = (1.0 - 2.0 * v) * tan_half * h / w;
            return vec4<f32>(normalize(c.forward.xyz + c.right.xyz * x + c.up.xyz * y), 1.0);
        }
    }
}
