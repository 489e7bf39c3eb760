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
            return vec4<f32>(normalize(perspective_ray_ndc(vec2<f32>(2.0 * u - 1.0, 1.0 - 2.0 * v))), 1.0);
        }
    }
}

/// A perspective camera's ray through clip-space point `ndc` (x right, y up, ±1 at the
/// picture's edges), `camera_ray_uv`'s before it normalises it: linear in `ndc`, so a
/// rasteriser interpolating it between a full-screen triangle's corners gives each fragment
/// the direction `camera_ray` gives its pixel, up to length.
fn perspective_ray_ndc(ndc: vec2<f32>) -> vec3<f32> {
    let c = &scene.camera;
    let tan_half = c.right.w;
    let x = ndc.x * tan_half;
    let y = ndc.y * tan_half * f32(c.height) / f32(c.width);
    return c.forward.xyz + c.right.xyz * x + c.up.xyz * y;
}

/// The picture point (x, y), in pixels from the top left corner (pixel (i, j)'s centre at
/// (i + ½, j + ½)), that `camera_ray_uv` maps to `dir` (mirrors `CameraRig::point_of`, its
/// inverse); z = 1 where a point of the picture looks that way, 0 behind a perspective camera
/// or outside a fisheye's field. Points outside the frame are returned: a splat there may still
/// reach an edge pixel.
fn camera_point_of(dir: Direction) -> vec3<f32> {
    let c = &scene.camera;
    let w = f32(c.width);
    let h = f32(c.height);
    let fov = c.forward.w;
    let f = dot(dir, c.forward.xyz);
    let r = dot(dir, c.right.xyz);
    let u = dot(dir, c.up.xyz);
    switch CAMERA_MODEL {
        case CAMERA_FISHEYE: {
            let s = sqrt(r * r + u * u);
            let rho = atan2(s, f) / (0.5 * fov);
            if (rho > 1.0) {
                return vec3<f32>(0.0);
            }
            var cp = 1.0;
            var sp = 0.0;
            if (s > 0.0) {
                cp = r / s;
                sp = u / s;
            }
            let half = 0.5 * min(w, h);
            return vec3<f32>(0.5 * w + rho * cp * half, 0.5 * h - rho * sp * half, 1.0);
        }
        case CAMERA_EQUIRECT: {
            // atan2, not asin(z): near the zenith asin loses half of f32's digits (a star 1°
            // from it would move a hundredth of a pixel of a 64-row panorama).
            let elevation = atan2(dir.z, length(dir.xy));
            let azimuth = atan2(dir.x, dir.y);
            return vec3<f32>((azimuth / (2.0 * PI) + 0.5) * w, (0.5 * PI - elevation) / PI * h, 1.0);
        }
        default: {
            if (f <= 0.0) {
                return vec3<f32>(0.0);
            }
            let tan_half = c.right.w;
            let px = r / f / tan_half;
            let py = u / f / (tan_half * h / w);
            return vec3<f32>(0.5 * w * (px + 1.0), 0.5 * h * (1.0 - py), 1.0);
        }
    }
}

/// The solid angle pixel (i, j) sees (mirrors `CameraRig::pixel_solid_angle`); 0 outside a
/// fisheye's circle. units: sr.
///
/// The same quantity as the CPU's, by formulas that keep f32's digits. The CPU's exact
/// perspective sum Σ ± atan(x y / √(1 + x² + y²)) over the corners takes differences of O(1)
/// terms to leave the pixel's 10⁻⁸ sr (a 4K pixel), which in f32 would keep nothing; its integrand
/// (1 + x² + y²)^(−3/2) over the pixel's rectangle of the image plane is smooth on the scale of
/// the plane, so 2 × 2 Gauss–Legendre nodes give it to (Δ/2)⁴/135 × its fourth derivative,
/// 10⁻¹⁰ relative for a 0.4° pixel. The equirect row band 2π/w (sin e₀ − sin e₁) is written as
/// the product 2π/w · 2 cos((e₀ + e₁)/2) sin((e₀ − e₁)/2), which does not cancel. The fisheye takes its
/// Jacobian in closed form, (θ_max/half)² sin θ / θ for the equidistant projection θ = ρ θ_max,
/// where the CPU takes central differences of its rays a quarter pixel apart (the same to
/// O(e²): 10⁻⁵ for a 180° 160-pixel circle).
fn camera_pixel_solid_angle(i: u32, j: u32) -> f32 {
    let c = &scene.camera;
    let w = f32(c.width);
    let h = f32(c.height);
    let fov = c.forward.w;
    switch CAMERA_MODEL {
        case CAMERA_FISHEYE: {
            let half = 0.5 * min(w, h);
            let dx = (f32(i) + 0.5 - 0.5 * w) / half;
            let dy = (0.5 * h - f32(j) - 0.5) / half;
            let rho = sqrt(dx * dx + dy * dy);
            // None where the CPU's differences, a quarter pixel either way along each axis,
            // leave the circle: the same pixels on the rim have no solid angle on both sides.
            let e = 0.25 / half;
            let reach = max(abs(dx), abs(dy)) + e;
            if (reach * reach + min(dx * dx, dy * dy) > 1.0) {
                return 0.0;
            }
            let theta_max = 0.5 * fov;
            let theta = rho * theta_max;
            var sinc = 1.0;
            if (theta > 0.0) {
                sinc = sin(theta) / theta;
            }
            let scale = theta_max / half;
            return scale * scale * sinc;
        }
        case CAMERA_EQUIRECT: {
            // cos of the row's middle elevation is sin of its middle polar angle.
            return 2.0 * PI / w * 2.0 * sin((f32(j) + 0.5) / h * PI) * sin(0.5 * PI / h);
        }
        default: {
            let tan_half = c.right.w;
            // The image plane at distance 1: pixels are square, 2 tan(fov/2)/w on a side.
            let side = 2.0 * tan_half / w;
            let x = (2.0 * (f32(i) + 0.5) / w - 1.0) * tan_half;
            let y = (1.0 - 2.0 * (f32(j) + 0.5) / h) * tan_half * h / w;
            // The 2-point rule's nodes at ±1/√3 of the half side.
            let node = 0.5 * side / sqrt(3.0);
            var sum = 0.0;
            for (var k = 0u; k < 4u; k++) {
                let px = x + select(-node, node, (k & 1u) != 0u);
                let py = y + select(-node, node, (k & 2u) != 0u);
                let q = 1.0 + px * px + py * py;
                sum += 1.0 / (q * sqrt(q));
            }
            return side * side * 0.25 * sum;
        }
    }
}
