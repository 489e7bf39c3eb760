//! Pictures: cameras, the two CPU integrators (brute-force march and Hillaire's sky-view LUT),
//! and tone mapping.

use crate::geometry::{ray_sphere_first_hit, ray_sphere_segment};
use crate::lut::{
    mu_phi_from_sky_view_uv, ray_intersects_ground, sky_view_uv_from_mu_phi, SkyViewAzimuth, SkyViewHorizon, Table2,
    SKY_VIEW_LUT_HEIGHT, SKY_VIEW_LUT_WIDTH,
};
use crate::night_vision::{
    gaussian_blur, inverse, mesopic_adaptation, rod_blur_sigma_deg, rod_colour, rod_luminance, scotopic_luminance,
    Matrix3, NightVision, MAX_BLUR_PX, MIN_BLUR_PX, SCOTOPIC_LIMIT_CD_M2,
};
use crate::refraction::ApparentDisc;
use crate::scattering::{Context, RaySample};
use crate::scene::{CameraModel, RenderPath, Scene};
use crate::spectrum::XYZ_TO_SRGB;
use crate::units::{Direction, Position, Spectrum, DEG};
use crate::Error;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};

/// Pixels x0..x1 of rows y0..y1 (half-open) of a picture, from its top left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PixelRect {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl PixelRect {
    /// Whether pixel (i, j) is in the rectangle.
    pub fn contains(&self, i: u32, j: u32) -> bool {
        (self.x0..self.x1).contains(&i) && (self.y0..self.y1).contains(&j)
    }
}

/// A camera resolved into a position and an orthonormal frame (scene frame).
#[derive(Clone, Copy, Debug)]
pub struct CameraRig {
    pub model: CameraModel,
    pub width: u32,
    pub height: u32,
    pub position: Position,
    pub forward: Direction,
    pub right: Direction,
    pub up: Direction,
    /// units: rad.
    pub fov: f64,
}

impl CameraRig {
    pub fn from_scene(scene: &Scene) -> Self {
        let c = &scene.camera;
        let default_fov = if c.model == CameraModel::Fisheye { 180.0 } else { 60.0 };
        let fov = c.fov_deg.unwrap_or(default_fov) * DEG;
        let (position, forward, up_hint) = match (c.position_m, c.look_at_m) {
            (Some(p), Some(target)) => (p, (target - p).normalize(), c.up.unwrap_or(Direction::Z)),
            _ => {
                // View azimuth is measured from the sun's compass azimuth.
                let sun = scene.resolved_suns().first().map(|s| s.direction).unwrap_or(Direction::Y);
                let sun_azimuth = sun.x.atan2(sun.y);
                let az = sun_azimuth + c.view_azimuth_deg * DEG;
                let forward = Scene::direction_from_elevation_azimuth(c.view_elevation_deg * DEG, az);
                (scene.observer_position(), forward, Direction::Z)
            }
        };
        // Any axis not along the view will do where the hint is: a camera looking along ±y with
        // up = ±y has neither the hint nor y to turn about.
        // (The hint is scaled to unit size first: any finite non-zero vector is a valid `up`.)
        let hint = up_hint / up_hint.abs().max_element();
        let right = [hint.normalize(), Direction::Y, Direction::X]
            .into_iter()
            .map(|axis| forward.cross(axis))
            .find(|r| r.length_squared() >= 1e-12)
            .unwrap_or(Direction::X)
            .normalize();
        let up = right.cross(forward);
        Self { model: c.model, width: c.width, height: c.height, position, forward, right, up, fov }
    }

    /// The ray direction through pixel (i, j)'s centre; `None` outside a fisheye's circle.
    pub fn ray(&self, i: u32, j: u32) -> Option<Direction> {
        self.ray_at(i as f64 + 0.5, j as f64 + 0.5)
    }

    /// The ray direction through the picture point (x, y), in pixels from the top left corner
    /// (pixel (i, j)'s centre is (i + ½, j + ½)); `None` outside a fisheye's circle.
    pub fn ray_at(&self, x: f64, y: f64) -> Option<Direction> {
        let (w, h) = (self.width as f64, self.height as f64);
        match self.model {
            CameraModel::Perspective => {
                let tan_half = (0.5 * self.fov).tan();
                let (u, v) = (x / w, y / h);
                let px = (2.0 * u - 1.0) * tan_half;
                let py = (1.0 - 2.0 * v) * tan_half * h / w;
                Some((self.forward + self.right * px + self.up * py).normalize())
            }
            CameraModel::Fisheye => {
                let half = 0.5 * w.min(h);
                let dx = (x - 0.5 * w) / half;
                let dy = (0.5 * h - y) / half;
                let rho = (dx * dx + dy * dy).sqrt();
                if rho > 1.0 {
                    return None;
                }
                let theta = rho * 0.5 * self.fov;
                let (cp, sp) = if rho > 0.0 { (dx / rho, dy / rho) } else { (1.0, 0.0) };
                Some(self.forward * theta.cos() + (self.right * cp + self.up * sp) * theta.sin())
            }
            CameraModel::Equirect => {
                let (u, v) = (x / w, y / h);
                Some(Scene::direction_from_elevation_azimuth(0.5 * PI - v * PI, (u - 0.5) * 2.0 * PI))
            }
        }
    }

    /// The picture point (x, y) that `ray_at` maps to `dir`: its inverse; `None` where no
    /// point of the picture looks that way (behind a perspective camera, outside a fisheye's
    /// field). Points outside the frame are returned: a splat there may still reach an edge pixel.
    pub fn point_of(&self, dir: Direction) -> Option<(f64, f64)> {
        self.projected(dir).and_then(|(x, y, seen)| seen.then_some((x, y)))
    }

    /// `point_of` with a fisheye's mapping continued past its field's circle (ρ > 1), where no
    /// pixel looks but the mapping stays continuous up to the direction behind the camera; the
    /// flag says whether a point of the picture looks along `dir` (false only past that circle).
    fn projected(&self, dir: Direction) -> Option<(f64, f64, bool)> {
        let (w, h) = (self.width as f64, self.height as f64);
        let (f, r, u) = (dir.dot(self.forward), dir.dot(self.right), dir.dot(self.up));
        match self.model {
            CameraModel::Perspective => {
                if f <= 0.0 {
                    return None;
                }
                let tan_half = (0.5 * self.fov).tan();
                let (px, py) = (r / f / tan_half, u / f / (tan_half * h / w));
                Some((0.5 * w * (px + 1.0), 0.5 * h * (1.0 - py), true))
            }
            CameraModel::Fisheye => {
                let s = (r * r + u * u).sqrt();
                let rho = s.atan2(f) / (0.5 * self.fov);
                let (cp, sp) = if s > 0.0 { (r / s, u / s) } else { (1.0, 0.0) };
                let half = 0.5 * w.min(h);
                Some((0.5 * w + rho * cp * half, 0.5 * h - rho * sp * half, rho <= 1.0))
            }
            CameraModel::Equirect => {
                let elevation = dir.z.clamp(-1.0, 1.0).asin();
                let azimuth = dir.x.atan2(dir.y);
                Some(((azimuth / (2.0 * PI) + 0.5) * w, (0.5 * PI - elevation) / PI * h, true))
            }
        }
    }

    /// The whole picture.
    pub fn full_frame(&self) -> PixelRect {
        PixelRect { x0: 0, y0: 0, x1: self.width, y1: self.height }
    }

    /// A rectangle of the picture holding every pixel whose ray lies within `radius` of `dir`
    /// (the cone a disc of that angular radius fills), or `None` where no pixel's can: where a
    /// pass draws such a disc over a picture drawn without it (`SkyRenderer::record_display`).
    ///
    /// Found from the cone's rim: where the cone keeps clear of the projection's singular
    /// directions (the plane through a perspective camera, the direction behind a fisheye, an
    /// equirect's poles), the picture of its rim encloses the picture of the cone, so the box of
    /// `RIM_POINTS` rim points holds it once the rim is widened by 1 % (more than the chords'
    /// 0.12 % inside the curve at 64 points) and the box by `MARGIN_PX` (round-off, pixel
    /// centres). An equirect cone across the picture's seam takes whole rows; a cone at or near
    /// a singular direction, the whole frame.
    pub fn pixels_within(&self, dir: Direction, radius: f64) -> Option<PixelRect> {
        const RIM_POINTS: usize = 64;
        const MARGIN_PX: f64 = 2.0;
        // Kept between the widened rim and a singular direction. units: rad.
        const CLEARANCE: f64 = 0.01;
        let dir = dir.normalize();
        let rim = radius * 1.01 + 1e-9;
        if !(dir.is_finite() && rim < 0.25 * PI) {
            return Some(self.full_frame());
        }
        let off_axis = dir.dot(self.forward).clamp(-1.0, 1.0).acos();
        let singular = match self.model {
            CameraModel::Perspective => {
                if off_axis - rim > 0.5 * PI {
                    return None;
                }
                off_axis + rim + CLEARANCE > 0.5 * PI
            }
            CameraModel::Fisheye => {
                if off_axis - rim > 0.5 * self.fov {
                    return None;
                }
                PI - off_axis < rim + CLEARANCE
            }
            CameraModel::Equirect => dir.z.abs().clamp(-1.0, 1.0).acos() < rim + CLEARANCE,
        };
        if singular {
            return Some(self.full_frame());
        }
        let (a, b) = crate::geometry::orthonormal_basis(dir);
        let (mut x_min, mut x_max, mut y_min, mut y_max) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for k in 0..RIM_POINTS {
            let phi = 2.0 * PI * k as f64 / RIM_POINTS as f64;
            let p = dir * rim.cos() + (a * phi.cos() + b * phi.sin()) * rim.sin();
            // Clear of the singular directions, every rim point projects.
            let (x, y, _) = self.projected(p)?;
            (x_min, x_max, y_min, y_max) = (x_min.min(x), x_max.max(x), y_min.min(y), y_max.max(y));
        }
        let (w, h) = (self.width as f64, self.height as f64);
        if self.model == CameraModel::Equirect && x_max - x_min > 0.5 * w {
            // Away from the poles a cone spans less than half the azimuths: across the seam.
            (x_min, x_max) = (0.0, w);
        }
        let clamp = |v: f64, n: f64| v.clamp(0.0, n) as u32;
        let rect = PixelRect {
            x0: clamp((x_min - MARGIN_PX).floor(), w),
            y0: clamp((y_min - MARGIN_PX).floor(), h),
            x1: clamp((x_max + MARGIN_PX).ceil(), w),
            y1: clamp((y_max + MARGIN_PX).ceil(), h),
        };
        (rect.x0 < rect.x1 && rect.y0 < rect.y1).then_some(rect)
    }

    /// The solid angle pixel (i, j) sees. Exact for a perspective pixel (the rectangle [x₀, x₁]
    /// × [y₀, y₁] of the image plane at distance 1 subtends Σ ± atan(x y / √(1 + x² + y²)) over
    /// its corners) and for an equirect row's band; a fisheye pixel's |∂ω/∂x × ∂ω/∂y| at its
    /// centre, by central differences of `ray_at` (the midpoint rule: 10⁻⁵ relative for a
    /// 1° pixel). `None` outside a fisheye's circle. units: sr.
    pub fn pixel_solid_angle(&self, i: u32, j: u32) -> Option<f64> {
        let (w, h) = (self.width as f64, self.height as f64);
        match self.model {
            CameraModel::Equirect => {
                return Some(crate::lighting::equirect_pixel_solid_angle(j, self.width, self.height))
            }
            CameraModel::Perspective => {
                let tan_half = (0.5 * self.fov).tan();
                let px = |x: f64| (2.0 * x / w - 1.0) * tan_half;
                let py = |y: f64| (1.0 - 2.0 * y / h) * tan_half * h / w;
                let corner = |x: f64, y: f64| (x * y / (1.0 + x * x + y * y).sqrt()).atan();
                let (x0, x1) = (px(i as f64), px(i as f64 + 1.0));
                let (y0, y1) = (py(j as f64 + 1.0), py(j as f64));
                return Some(corner(x1, y1) - corner(x0, y1) - corner(x1, y0) + corner(x0, y0));
            }
            CameraModel::Fisheye => {}
        }
        let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
        let e = 0.25;
        let dx = (self.ray_at(x + e, y)? - self.ray_at(x - e, y)?) / (2.0 * e);
        let dy = (self.ray_at(x, y + e)? - self.ray_at(x, y - e)?) / (2.0 * e);
        Some(dx.cross(dy).length())
    }

    /// The angle between neighbouring pixels at the picture's centre, √Ω of its middle pixel
    /// (an equirect's at the horizon). units: degrees.
    pub fn pixel_pitch_deg(&self) -> f64 {
        let centre = self.pixel_solid_angle(self.width / 2, self.height / 2);
        centre.map_or(0.0, |omega| omega.sqrt() / DEG)
    }
}

/// Point sources drawn into a picture: each one's irradiance shared among the four pixels
/// round it by bilinear (tent) weights, each share turned into radiance by its pixel's solid
/// angle, so Σ L Ω over the picture is the source's irradiance wherever it falls between pixel
/// centres: no aliasing, no flicker as the camera turns, at any resolution (`stars.rs`).
#[derive(Clone, Debug, Default)]
pub struct PointSplats {
    /// (pixel index j·width + i, radiance added), sorted by index.
    splats: Vec<(usize, Spectrum)>,
}

impl PointSplats {
    /// The splats of `sources` (direction, irradiance) in `rig`'s picture. An equirect picture
    /// wraps its columns and keeps its edge rows' shares in them (the poles); the other models
    /// lose the shares that fall outside the frame, as light outside the view.
    pub fn new(rig: &CameraRig, sources: impl IntoIterator<Item = (Direction, Spectrum)>) -> Self {
        let (w, h) = (rig.width as i64, rig.height as i64);
        let mut splats = Vec::new();
        for (dir, irradiance) in sources {
            let Some((x, y)) = rig.point_of(dir) else { continue };
            let (fx, fy) = (x - 0.5, y - 0.5);
            let (i0, j0) = (fx.floor(), fy.floor());
            let (tx, ty) = (fx - i0, fy - j0);
            for (di, wx) in [(0, 1.0 - tx), (1, tx)] {
                for (dj, wy) in [(0, 1.0 - ty), (1, ty)] {
                    let (mut i, mut j) = (i0 as i64 + di, j0 as i64 + dj);
                    if rig.model == CameraModel::Equirect {
                        i = i.rem_euclid(w);
                        j = j.clamp(0, h - 1);
                    }
                    let weight = wx * wy;
                    if weight <= 0.0 || !(0..w).contains(&i) || !(0..h).contains(&j) {
                        continue;
                    }
                    let Some(omega) = rig.pixel_solid_angle(i as u32, j as u32) else { continue };
                    splats.push(((j * w + i) as usize, irradiance * (weight / omega)));
                }
            }
        }
        splats.sort_by_key(|s| s.0);
        Self { splats }
    }

    /// Add the splats that fall in rows [y0, y1) to `rows` (those rows, `width` pixels each).
    pub fn add_to_rows(&self, rows: &mut [[f32; 3]], width: u32, y0: u32, y1: u32) {
        let (start, end) = ((y0 * width) as usize, (y1 * width) as usize);
        let first = self.splats.partition_point(|s| s.0 < start);
        for &(k, l) in self.splats[first..].iter().take_while(|s| s.0 < end) {
            let p = &mut rows[k - start];
            *p = [p[0] + l.x as f32, p[1] + l.y as f32, p[2] + l.z as f32];
        }
    }

    pub fn is_empty(&self) -> bool {
        self.splats.is_empty()
    }
}

/// Hillaire 2020 §5.3 sky-view LUT for one camera: the radiance over view directions in the
/// camera's local frame, azimuth measured from a reference light, summed over every light. Above
/// the horizon it is the in-scattering; below, the in-scattering plus the ground's radiance
/// attenuated by the air in front of it (for a uniform spherical ground, a function of the
/// direction alone). Airless bodies outside the atmosphere (the Moon) are not in the table: a
/// view ray reaches them only after leaving the air, so each pixel draws them over it, as it
/// draws the suns' discs.
pub struct SkyView {
    table: Table2,
    azimuth: SkyViewAzimuth,
    up: Direction,
    /// The horizontal frame of the azimuth: toward the reference light (φ = 0), and up × that
    /// (φ = +90°).
    light_horizontal: Direction,
    light_side: Direction,
    r: f64,
    bottom_radius: f64,
    horizon: SkyViewHorizon,
    /// Each sun's disc as the camera sees it (`ApparentDisc`), when the scene draws them.
    discs: Vec<ApparentDisc>,
}

impl SkyView {
    /// Whether the sky-view path can draw this scene: body 0 has an atmosphere with the camera
    /// inside it, every other body is airless and clear of that atmosphere (a view ray meets it
    /// only in space), there is a light, and not the reference mode (which path traces per ray).
    pub fn applies(ctx: &Context, rig: &CameraRig) -> bool {
        ctx.scene.render.multiple_scattering != crate::scene::MultipleScatteringMode::Reference
            && Self::fits(&ctx.scene, &ctx.lights, rig.position)
    }

    /// The geometry `applies` asks for, which the GPU's LUT path asks for too: a light, the
    /// camera inside body 0's atmosphere, every other body airless and clear of it.
    pub fn fits(scene: &Scene, lights: &[crate::scattering::LightSource], camera: Position) -> bool {
        let Some((planet, others)) = scene.bodies.split_first() else { return false };
        let Some(atmosphere) = planet.atmosphere.as_ref() else { return false };
        !lights.is_empty()
            && (camera - planet.centre_m).length() < atmosphere.top_radius
            && others.iter().all(|b| {
                b.atmosphere.is_none() && (b.centre_m - planet.centre_m).length() > atmosphere.top_radius + b.radius_m
            })
    }

    /// The azimuth layout for `ctx`'s scene: half where one light and one body leave the sky
    /// symmetric about the light's vertical plane.
    pub fn azimuth_of(bodies: usize, lights: usize) -> SkyViewAzimuth {
        if bodies == 1 && lights == 1 {
            SkyViewAzimuth::Half
        } else {
            SkyViewAzimuth::Full
        }
    }

    /// Build for a camera at `position` with a half-azimuth table `half_width` × `height`.
    pub fn build(ctx: &Context, position: Position, half_width: usize, height: usize) -> Self {
        let body = &ctx.scene.bodies[0];
        let atmosphere = body.atmosphere.as_ref().expect("sky view needs an atmosphere");
        let rel = position - body.centre_m;
        let r = rel.length();
        let up = rel / r;
        let reference =
            &ctx.lights[sky_view_reference_light(body.centre_m, atmosphere.bottom_radius, &ctx.lights, position)];
        let (light_horizontal, light_side) = horizontal_frame(up, reference.direction_from(position));
        let azimuth = Self::azimuth_of(ctx.scene.bodies.len(), ctx.lights.len());
        let width = azimuth.width(half_width);
        let rb = atmosphere.bottom_radius;
        let horizon = SkyViewHorizon::at(rb, r);
        let background = ctx.sky_background();
        let table = Table2::from_fn(width, height, |u, v| {
            let (mu, cos_phi, sin_phi) = mu_phi_from_sky_view_uv(horizon, u, v, azimuth, (width, height));
            let sin_theta = (1.0 - mu * mu).max(0.0).sqrt();
            let dir = (up * mu + (light_horizontal * cos_phi + light_side * sin_phi) * sin_theta).normalize();
            let Some((t0, t1)) = ray_sphere_segment(rel, dir, Position::ZERO, atmosphere.top_radius) else {
                return Spectrum::ZERO;
            };
            let ground = ray_sphere_first_hit(rel, dir, Position::ZERO, rb).filter(|&t| t < t1);
            let t_end = ground.unwrap_or(t1);
            let (in_scattered, transmittance) =
                ctx.in_scattering(0, position + dir * t0, dir, t_end - t0, &ctx.lights, SKY_VIEW_STEPS);
            // The ground seen along dir depends on dir alone (one uniform sphere): its sunlit,
            // sky-lit radiance through the air in front of it is baked into the lower rows, so a
            // ground pixel costs what a sky pixel does (one table sample).
            match ground {
                Some(t) => in_scattered + transmittance * ctx.surface_radiance(0, position + dir * t, -dir),
                None => in_scattered + transmittance * background,
            }
        });
        let discs = if ctx.scene.render.sun_disc {
            ctx.lights
                .iter()
                .filter(|l| l.emitter.is_none())
                .map(|l| {
                    ApparentDisc::seen_from(
                        atmosphere.refraction_table(),
                        rel,
                        l.direction_from(position),
                        l.angular_radius,
                        l.disc_radiance(),
                        &l.limb_darkening,
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        Self { table, azimuth, up, light_horizontal, light_side, r, bottom_radius: rb, horizon, discs }
    }

    /// Radiance along `dir` from the camera: the table (in-scattering, and below the horizon the
    /// ground through the air in front of it), plus, through T(camera → top), the nearest
    /// airless body the ray meets in space or else the suns' discs linearised about their
    /// apparent centres (`ApparentDisc`). `transmittance` is to the top of the atmosphere for a
    /// sky ray; for a ground ray it is T(camera → ground) from the transmittance LUT.
    pub fn radiance(&self, ctx: &Context, dir: Direction) -> RaySample {
        let mu = dir.dot(self.up);
        let horizontal = dir - self.up * mu;
        let h = horizontal.length();
        let phi = if h > 1e-12 {
            ((horizontal.dot(self.light_horizontal) / h).clamp(-1.0, 1.0), horizontal.dot(self.light_side) / h)
        } else {
            (1.0, 0.0)
        };
        let size = (self.table.width, self.table.height);
        let (u, v) = sky_view_uv_from_mu_phi(self.horizon, mu, phi, self.azimuth, size);
        let ground = ray_intersects_ground(self.bottom_radius, self.r, mu);
        let half = self.table.height / 2;
        let rows = if ground { (half, self.table.height - 1) } else { (0, half - 1) };
        let mut sample = RaySample { diffuse: self.table.sample_clamped(u, v, rows), ..Default::default() };
        let tables = ctx.tables[0].as_ref().expect("sky view has tables");
        if ground {
            let t = crate::lut::distance_to_bottom_atmosphere_boundary(self.bottom_radius, self.r, mu);
            let n = (self.up * self.r + dir * t).normalize();
            // T(camera → ground) = T(ground → top) / T(camera → top), both along −dir (Bruneton
            // 2017, GetTransmittance).
            let t_ground = tables.transmittance_to_top(self.bottom_radius, -dir.dot(n));
            let t_camera = tables.transmittance_to_top(self.r, -mu);
            sample.transmittance = (t_ground / t_camera.max(Spectrum::splat(1e-30))).min(Spectrum::ONE);
            return sample;
        }
        sample.transmittance = tables.transmittance_to_top(self.r, mu);
        let camera = ctx.scene.bodies[0].centre_m + self.up * self.r;
        let body_hit = ctx.scene.bodies[1..]
            .iter()
            .enumerate()
            .filter_map(|(k, b)| ray_sphere_first_hit(camera, dir, b.centre_m, b.radius_m).map(|t| (t, k + 1)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match body_hit {
            Some((t, i)) => sample.diffuse += sample.transmittance * ctx.surface_radiance(i, camera + dir * t, -dir),
            None => {
                for disc in &self.discs {
                    sample.sun += sample.transmittance * disc.radiance(dir);
                }
            }
        }
        sample
    }
}

/// The light a sky-view table's azimuth is measured from, which its crowded columns resolve
/// best (the sun's aureole, or at night the Moon's): the brightest light whose direction from
/// `camera` clears the planet (centre `planet_centre`, radius `bottom_radius`), else the
/// brightest. The GPU's sky-view frame takes the same.
pub fn sky_view_reference_light(
    planet_centre: Position,
    bottom_radius: f64,
    lights: &[crate::scattering::LightSource],
    camera: Position,
) -> usize {
    let key = |l: &crate::scattering::LightSource| {
        let clears = ray_sphere_first_hit(camera, l.direction_from(camera), planet_centre, bottom_radius).is_none();
        (clears, l.irradiance.element_sum())
    };
    (0..lights.len())
        .max_by(|&a, &b| {
            let (ka, kb) = (key(&lights[a]), key(&lights[b]));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(b.cmp(&a))
        })
        .unwrap_or(0)
}

/// The horizontal frame at a point whose zenith is `up`: the horizontal direction toward
/// `toward` (any, where `toward` is vertical), and up × that.
pub fn horizontal_frame(up: Direction, toward: Direction) -> (Direction, Direction) {
    let mut horizontal = toward - up * toward.dot(up);
    if horizontal.length_squared() < 1e-18 {
        horizontal = crate::geometry::orthonormal_basis(up).0;
    }
    let horizontal = horizontal.normalize();
    (horizontal, up.cross(horizontal))
}

/// Steps per sky-view texel. With the quadratic crowding of `march_steps` and exact per-step
/// integration, 32 steps stay within 0.1 % of the 64-step march (`sky_view_path_matches_the_march`).
pub const SKY_VIEW_STEPS: usize = 32;

/// The CPU sky-view table size as a multiple of the GPU's in each direction: 1, the same
/// 192 × 108 table, which keeps the CPU fast path within 0.5 % of the brute-force march
/// (`tests/scenes.rs`, `sky_view_path_matches_the_march`) and draws what the GPU draws.
pub const CPU_SKY_VIEW_SCALE: usize = 1;

/// Renders rows of linear radiance for a scene and camera.
pub struct Renderer<'a> {
    pub ctx: &'a Context,
    pub rig: CameraRig,
    sky_view: Option<SkyView>,
    pub include_sun: bool,
    /// The scene's stars in this picture (`stars.rs`): point sources, added to the rows.
    stars: PointSplats,
}

impl<'a> Renderer<'a> {
    pub fn new(ctx: &'a Context, rig: CameraRig) -> Result<Self, Error> {
        let sky_view = Self::uses_sky_view(ctx, &rig)?.then(|| {
            SkyView::build(
                ctx,
                rig.position,
                SKY_VIEW_LUT_WIDTH * CPU_SKY_VIEW_SCALE,
                SKY_VIEW_LUT_HEIGHT * CPU_SKY_VIEW_SCALE,
            )
        });
        let seen = crate::stars::stars_seen(ctx, rig.position)?;
        let stars = PointSplats::new(&rig, seen.iter().map(|s| (s.direction, s.irradiance)));
        Ok(Self { ctx, rig, sky_view, include_sun: ctx.scene.render.sun_disc, stars })
    }

    /// Whether a renderer of `ctx` for `rig` draws from the sky-view LUT (else by the march), as
    /// the scene's `render.path` asks; an error where it asks for the sky-view path and that
    /// does not apply.
    pub fn uses_sky_view(ctx: &Context, rig: &CameraRig) -> Result<bool, Error> {
        let applies = SkyView::applies(ctx, rig);
        match ctx.scene.render.path {
            RenderPath::Auto => Ok(applies),
            RenderPath::March => Ok(false),
            RenderPath::SkyView if applies => Ok(true),
            RenderPath::SkyView => Err(Error::invalid(
                "render.path",
                "sky-view",
                "march or auto for this scene: the sky-view LUT needs the camera inside body 0's atmosphere, a light, and every other body airless and outside that atmosphere",
            )),
        }
    }

    /// The name of the integrator a renderer of `ctx` for `rig` would use (`path_name`),
    /// without building its sky-view table.
    pub fn path_name_for(ctx: &Context, rig: &CameraRig) -> Result<&'static str, Error> {
        Ok(Self::name_of_path(Self::uses_sky_view(ctx, rig)?))
    }

    fn name_of_path(sky_view: bool) -> &'static str {
        if sky_view {
            "sky-view"
        } else {
            "march"
        }
    }

    /// Which integrator this renderer uses, for `--json` reports.
    pub fn path_name(&self) -> &'static str {
        Self::name_of_path(self.sky_view.is_some())
    }

    /// Linear radiance (sun disc included unless turned off) of pixel (i, j).
    pub fn pixel(&self, i: u32, j: u32) -> Spectrum {
        self.rig.ray(i, j).map_or(Spectrum::ZERO, |dir| self.radiance_toward(dir))
    }

    /// Linear radiance seen from the camera along `dir` (scene frame), as a pixel would show it.
    pub fn radiance_toward(&self, dir: Direction) -> Spectrum {
        let s = match &self.sky_view {
            Some(sv) => sv.radiance(self.ctx, dir),
            None => self.ctx.radiance(self.rig.position, dir),
        };
        if self.include_sun {
            s.diffuse + s.sun
        } else {
            s.diffuse
        }
    }

    /// Rows [y0, y1) as RGB f32, rendered in parallel. Checks `cancel` between rows.
    pub fn render_rows(&self, y0: u32, y1: u32, cancel: &AtomicBool) -> Result<Vec<[f32; 3]>, Error> {
        let w = self.rig.width as usize;
        let mut out = vec![[0f32; 3]; w * (y1 - y0) as usize];
        out.par_chunks_mut(w).enumerate().try_for_each(|(k, row)| {
            if cancel.load(Ordering::Relaxed) {
                return Err(Error::Interrupted);
            }
            let j = y0 + k as u32;
            for (i, px) in row.iter_mut().enumerate() {
                let l = self.pixel(i as u32, j);
                *px = [l.x as f32, l.y as f32, l.z as f32];
            }
            Ok(())
        })?;
        self.stars.add_to_rows(&mut out, self.rig.width, y0, y1);
        Ok(out)
    }
}

/// Anything that renders rows of linear RGB: the writers take one.
pub trait RowSource: Sync {
    /// (width, height) in pixels.
    fn size(&self) -> (u32, u32);
    /// Rows [y0, y1) as RGB f32.
    fn render_rows(&self, y0: u32, y1: u32, cancel: &AtomicBool) -> Result<Vec<[f32; 3]>, Error>;
    /// Whether the rows have a scotopic luminance too (a spectral picture: CIE 1951's V′ over
    /// its wavelengths), which an EXR keeps as a fourth channel.
    fn has_scotopic(&self) -> bool {
        false
    }
    /// Rows [y0, y1) and, where `has_scotopic`, their scotopic luminance (scotopic cd m⁻²).
    fn render_rows_with_scotopic(&self, y0: u32, y1: u32, cancel: &AtomicBool) -> Result<RowsWithScotopic, Error> {
        Ok((self.render_rows(y0, y1, cancel)?, None))
    }
}

/// Rows of RGB and, where the source has it, the scotopic luminance of each pixel.
pub type RowsWithScotopic = (Vec<[f32; 3]>, Option<Vec<f32>>);

impl RowSource for Renderer<'_> {
    fn size(&self) -> (u32, u32) {
        (self.rig.width, self.rig.height)
    }
    fn render_rows(&self, y0: u32, y1: u32, cancel: &AtomicBool) -> Result<Vec<[f32; 3]>, Error> {
        Renderer::render_rows(self, y0, y1, cancel)
    }
}

/// A spectral picture: one three-wavelength renderer per batch, combined per pixel into XYZ with
/// the CIE functions and then into linear sRGB. units: cd m⁻² (luminance-weighted sRGB).
pub struct SpectralRenderer<'a> {
    renderers: Vec<Renderer<'a>>,
    /// For each batch, the XYZ weight of each of its three channels (0 for a repeated padding
    /// wavelength).
    weights: Vec<[Spectrum; 3]>,
    /// For each batch, the scotopic weight K′_m V′ Δλ of each channel (0 for padding).
    scotopic_weights: Vec<[f64; 3]>,
}

impl<'a> SpectralRenderer<'a> {
    /// `contexts[b]` is the scene at the wavelengths of `sampling.batches()[b]`.
    pub fn new(contexts: &'a [Context], sampling: &crate::spectrum::SpectralSampling) -> Result<Self, Error> {
        let renderers = contexts
            .iter()
            .map(|ctx| Renderer::new(ctx, CameraRig::from_scene(&ctx.scene)))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            renderers,
            weights: sampling.batch_xyz_weights(),
            scotopic_weights: sampling.batch_scotopic_weights(),
        })
    }

    pub fn path_name(&self) -> &'static str {
        self.renderers.first().map_or("march", |r| r.path_name())
    }

    /// Linear sRGB (cd m⁻²) seen from the camera along `dir`, as a pixel would show it.
    pub fn radiance_toward(&self, dir: Direction) -> Spectrum {
        let mut xyz = Spectrum::ZERO;
        for (r, w) in self.renderers.iter().zip(&self.weights) {
            let l = r.radiance_toward(dir);
            xyz += w[0] * l.x + w[1] * l.y + w[2] * l.z;
        }
        crate::spectrum::srgb_from_xyz(xyz)
    }
}

impl RowSource for SpectralRenderer<'_> {
    fn size(&self) -> (u32, u32) {
        self.renderers.first().map_or((0, 0), |r| (r.rig.width, r.rig.height))
    }
    fn render_rows(&self, y0: u32, y1: u32, cancel: &AtomicBool) -> Result<Vec<[f32; 3]>, Error> {
        Ok(self.render_rows_with_scotopic(y0, y1, cancel)?.0)
    }
    fn has_scotopic(&self) -> bool {
        true
    }
    fn render_rows_with_scotopic(&self, y0: u32, y1: u32, cancel: &AtomicBool) -> Result<RowsWithScotopic, Error> {
        let (mut xyz, mut scotopic): (Vec<Spectrum>, Vec<f64>) = (Vec::new(), Vec::new());
        for ((r, w), v) in self.renderers.iter().zip(&self.weights).zip(&self.scotopic_weights) {
            let rows = r.render_rows(y0, y1, cancel)?;
            if xyz.is_empty() {
                (xyz, scotopic) = (vec![Spectrum::ZERO; rows.len()], vec![0.0; rows.len()]);
            }
            for ((acc, s), p) in xyz.iter_mut().zip(scotopic.iter_mut()).zip(rows) {
                let p = p.map(f64::from);
                *acc += w[0] * p[0] + w[1] * p[1] + w[2] * p[2];
                *s += v[0] * p[0] + v[1] * p[1] + v[2] * p[2];
            }
        }
        let rgb = xyz
            .into_iter()
            .map(|v| {
                let c = crate::spectrum::srgb_from_xyz(v);
                [c.x as f32, c.y as f32, c.z as f32]
            })
            .collect();
        Ok((rgb, Some(scotopic.into_iter().map(|s| s as f32).collect())))
    }
}

/// Display mapping for RGB mode: white balance by the sun's colour, `exposure_ev` stops, the
/// soft-clipping curve 1 − e^(−x) of Bruneton's demo (which keeps the sun's halo and a bright
/// sky from clipping flat), then the sRGB transfer function.
#[derive(Clone, Copy, Debug)]
pub struct ToneMap {
    pub white_point: Spectrum,
    pub exposure: f64,
    /// Whether a writer meters `exposure` from the picture before applying it (`metered`).
    pub auto_exposure: bool,
    /// Whether the picture shows what the dark-adapted eye sees (`night_vision.rs`).
    pub night_vision: NightVision,
    /// The pixel's absolute CIE XYZ (cd m⁻²) from its values: for a three-channel picture
    /// each channel standing for its band (`ToneMap::channel_xyz`), for a spectral one the
    /// sRGB matrix.
    pub to_xyz: Matrix3,
    /// Its inverse, and the white point's photopic over scotopic luminance, which keeps the rod
    /// image's white as bright as the picture's (`with_night_vision`).
    pub from_xyz: Matrix3,
    pub rod_white_scale: f64,
    /// The rod image's share of each pixel, 1 − m (`with_night_vision`, `adapted`).
    pub rod_weight: f64,
    /// The angle between neighbouring pixels at the picture's centre (`CameraRig::
    /// pixel_pitch_deg`), which turns the rods' blur into pixels; 0 where unknown (no blur).
    pub pixel_pitch_deg: f64,
    /// σ of the rod image's blur in pixels (`adapted`; 0: none, the rods resolving the pixels).
    pub rod_blur_px: f64,
}

/// Samples across and down the picture that automatic exposure meters (`ToneMap::metered`):
/// the pixel at ((i + ½) W/64, (j + ½) H/36) for every i, j, the same on the CPU and the GPU
/// (`exposure_meter.wgsl`, one workgroup of 64 taking 36 samples each). A sky's luminance
/// varies smoothly, so 2 304 samples meter it as all its pixels would, and a sun's disc, a few
/// samples at most, moves their logarithmic mean little.
pub const METERING_GRID: (u32, u32) = (64, 36);

/// The curve's input that automatic exposure gives the picture's log-average luminance: what the
/// default scene's picture (`earth`, the sun 10° up, 1 stop down) has at its fixed exposure
/// (`tests/auto_exposure.rs`), so that daylight looks the same either way and a moonlit night as
/// bright as the day.
pub const AUTO_EXPOSURE_KEY: f64 = 0.46;

/// Radiance (W m⁻² sr⁻¹ nm⁻¹) to the curve's input at 0 EV: Bruneton's demo's exposure of 10 for
/// spectral radiance, which puts a clear noon zenith near mid-grey.
pub const EXPOSURE_AT_0_EV: f64 = 10.0;

impl ToneMap {
    pub fn new(sun_irradiance: Spectrum, exposure_ev: f64) -> Self {
        let mean = sun_irradiance.element_sum() / 3.0;
        let white_point = if mean > 0.0 { sun_irradiance / mean } else { Spectrum::ONE };
        Self {
            white_point: white_point.max(Spectrum::splat(1e-6)),
            exposure: EXPOSURE_AT_0_EV * 2f64.powf(exposure_ev),
            auto_exposure: false,
            night_vision: NightVision::Off,
            to_xyz: SRGB_TO_XYZ,
            from_xyz: XYZ_TO_SRGB,
            rod_white_scale: 0.0,
            rod_weight: 0.0,
            pixel_pitch_deg: 0.0,
            rod_blur_px: 0.0,
        }
    }

    /// The tone map of `scene`'s three-channel picture, as `skyscatter render` writes it: white
    /// balance by its first sun, its camera's exposure, automatic exposure and night vision
    /// (each channel standing for its band, `channel_xyz`).
    pub fn of_scene(scene: &Scene) -> Self {
        let sun = scene.suns.first().map_or(Spectrum::ONE, |s| s.irradiance);
        Self::new(sun, scene.camera.exposure_ev).for_camera_of(scene, Self::channel_xyz(scene.wavelengths_nm))
    }

    /// The tone map of `scene`'s spectral picture (linear sRGB in cd m⁻²): the photometric
    /// exposure `ev100` and its camera's settings, as `of_scene`.
    pub fn photometric_of_scene(scene: &Scene, ev100: f64) -> Self {
        Self::photometric(ev100, scene.camera.exposure_ev).for_camera_of(scene, SRGB_TO_XYZ)
    }

    /// This tone map with `scene`'s camera's automatic exposure and night vision, for pixels
    /// whose XYZ is `to_xyz` times their values.
    fn for_camera_of(self, scene: &Scene, to_xyz: Matrix3) -> Self {
        let pitch = CameraRig::from_scene(scene).pixel_pitch_deg();
        self.with_auto_exposure(scene.camera.auto_exposure).with_night_vision(scene.camera.night_vision, to_xyz, pitch)
    }

    /// This tone map, metered by its writer where `on` (`Camera::auto_exposure`).
    pub fn with_auto_exposure(self, on: bool) -> Self {
        Self { auto_exposure: on, ..self }
    }

    /// This tone map with night vision `mode` for pixels whose absolute XYZ is `to_xyz` times
    /// their values, `pixel_pitch_deg` apart (`CameraRig::pixel_pitch_deg`): `On` is rods
    /// alone; `Auto` is settled from the picture, and so is the rods' blur (`adapted`).
    pub fn with_night_vision(self, mode: NightVision, to_xyz: Matrix3, pixel_pitch_deg: f64) -> Self {
        let rod_weight = if mode == NightVision::On { 1.0 } else { 0.0 };
        let Some(from_xyz) = inverse(&to_xyz) else {
            // No colours to see: leave the picture as it is.
            return Self { night_vision: NightVision::Off, ..self };
        };
        let white = crate::night_vision::apply(&to_xyz, self.white_point);
        let white_scotopic = scotopic_luminance(white);
        let rod_white_scale = if white_scotopic > 0.0 { white.y / white_scotopic } else { 0.0 };
        Self { night_vision: mode, to_xyz, from_xyz, rod_white_scale, rod_weight, pixel_pitch_deg, ..self }
    }

    /// The XYZ matrix of a three-channel picture at `channels_nm`: each channel's value is
    /// spectral radiance standing for its band (`airglow::channel_bands`), so its column is
    /// 683 ∫ (x̄, ȳ, z̄) dλ over the band (1 nm steps). units: cd m⁻² per W m⁻² sr⁻¹ nm⁻¹.
    pub fn channel_xyz(channels_nm: [f64; 3]) -> Matrix3 {
        let t = crate::spectrum::tables();
        let columns = crate::airglow::channel_bands(channels_nm).map(|(lo, hi)| {
            let n = (hi - lo).ceil().max(1.0) as usize;
            let dl = (hi - lo) / n as f64;
            (0..n).map(|k| t.cie_xyz(lo + (k as f64 + 0.5) * dl) * dl).sum::<Spectrum>()
                * crate::spectrum::MAX_LUMINOUS_EFFICACY
        });
        std::array::from_fn(|row| std::array::from_fn(|c| columns[c][row]))
    }

    /// Whether a writer must hold the whole picture before mapping it (`picture`): to meter
    /// its exposure or its eye's adaptation, or to blur the rod image.
    pub fn needs_picture(&self) -> bool {
        self.auto_exposure || self.night_vision != NightVision::Off
    }

    /// This tone map settled from the picture it maps: its exposure metered where automatic
    /// (`metered`); under night vision the photopic and scotopic log-average luminances over
    /// `METERING_GRID` give the rod weight 1 − m of CIE 191 (`Auto`) and the rods' blur, at the
    /// photopic adaptation luminance (at most `SCOTOPIC_LIMIT_CD_M2` under `On`).
    pub fn adapted(&self, pixels: &[[f32; 3]], width: u32, height: u32) -> Self {
        let mut t = if self.auto_exposure { self.metered(pixels, width, height) } else { *self };
        if self.night_vision != NightVision::Off {
            let (n_x, n_y) = METERING_GRID;
            let (mut sum_p, mut sum_s, mut count) = (0.0, 0.0, 0u32);
            for j in 0..n_y {
                let y = metering_coordinate(j, n_y, height);
                for i in 0..n_x {
                    let p = pixels[(y * width + metering_coordinate(i, n_x, width)) as usize];
                    let xyz =
                        crate::night_vision::apply(&self.to_xyz, Spectrum::new(p[0] as f64, p[1] as f64, p[2] as f64));
                    let s = scotopic_luminance(xyz);
                    if xyz.y > 0.0 && s > 0.0 {
                        (sum_p, sum_s, count) = (sum_p + xyz.y.ln(), sum_s + s.ln(), count + 1);
                    }
                }
            }
            let (l_p, l_s) = ((sum_p / count.max(1) as f64).exp(), (sum_s / count.max(1) as f64).exp());
            let l_a = if self.night_vision == NightVision::On { l_p.min(SCOTOPIC_LIMIT_CD_M2) } else { l_p };
            if self.night_vision == NightVision::Auto {
                t.rod_weight = if count > 0 { 1.0 - mesopic_adaptation(l_p, l_s) } else { 1.0 };
            }
            let sigma_px =
                if self.pixel_pitch_deg > 0.0 { rod_blur_sigma_deg(l_a) / self.pixel_pitch_deg } else { 0.0 };
            let blurs = count > 0 && t.rod_weight > 0.0 && sigma_px >= MIN_BLUR_PX;
            t.rod_blur_px = if blurs { sigma_px.min(MAX_BLUR_PX) } else { 0.0 };
        }
        t
    }

    /// The log-average luminance exp(mean ln Y) of `pixels` (`width` × `height`, rows in order)
    /// over `METERING_GRID`, Y the Rec. 709 luminance of the white-balanced radiance. Black
    /// samples (space, a body's night side) are left out: they have no logarithm, and a camera
    /// pointed at a lit limb exposes for the limb. `None` where every sample is black.
    pub fn log_average_luminance(&self, pixels: &[[f32; 3]], width: u32, height: u32) -> Option<f64> {
        let (n_x, n_y) = METERING_GRID;
        let (mut sum, mut count) = (0.0, 0u32);
        for j in 0..n_y {
            let y = metering_coordinate(j, n_y, height);
            for i in 0..n_x {
                let x = metering_coordinate(i, n_x, width);
                let l = pixels[(y * width + x) as usize];
                let luminance = (0..3).map(|c| REC709_LUMINANCE[c] * l[c] as f64 / self.white_point[c]).sum::<f64>();
                if luminance > 0.0 {
                    sum += luminance.ln();
                    count += 1;
                }
            }
        }
        (count > 0).then(|| (sum / count as f64).exp())
    }

    /// The exposure automatic exposure gives `pixels`: their log-average luminance at
    /// `AUTO_EXPOSURE_KEY`; this tone map's own exposure where every sample is black.
    pub fn metered(&self, pixels: &[[f32; 3]], width: u32, height: u32) -> Self {
        let exposure =
            self.log_average_luminance(pixels, width, height).map_or(self.exposure, |y| AUTO_EXPOSURE_KEY / y);
        Self { exposure, ..*self }
    }

    /// Photometric exposure for luminance images (cd m⁻²): the saturation-based sensitivity of
    /// ISO 12232 as used in Lagarde & de Rousiers 2014 ("Moving Frostbite to PBR", §5.1), where
    /// the luminance that saturates the sensor is L_max = 1.2 · 2^EV100; then `exposure_ev`
    /// extra stops. No white balance: the CIE matrix already maps to D65 white.
    pub fn photometric(ev100: f64, exposure_ev: f64) -> Self {
        Self {
            white_point: Spectrum::ONE,
            exposure: 2f64.powf(exposure_ev) / (1.2 * 2f64.powf(ev100)),
            auto_exposure: false,
            night_vision: NightVision::Off,
            to_xyz: SRGB_TO_XYZ,
            from_xyz: XYZ_TO_SRGB,
            rod_white_scale: 0.0,
            rod_weight: 0.0,
            pixel_pitch_deg: 0.0,
            rod_blur_px: 0.0,
        }
    }

    /// The pixel as the eye sees it (`night_vision.rs`): (1 − w) its own colour plus w the rod
    /// image, w = `rod_weight`, the rod image's white at the white point's luminance. The
    /// pixel itself where w = 0.
    pub fn seen(&self, l: [f32; 3]) -> [f32; 3] {
        if self.rod_weight <= 0.0 {
            return l;
        }
        self.seen_with_rods(l, self.rod_luminance(l))
    }

    /// The rod image's luminance at a pixel of value `l` (`night_vision::rod_luminance`).
    pub fn rod_luminance(&self, l: [f32; 3]) -> f64 {
        rod_luminance(&self.to_xyz, Spectrum::new(l[0] as f64, l[1] as f64, l[2] as f64), self.rod_white_scale)
    }

    /// `seen` with the rod image's luminance `rod` given (blurred, in `picture`).
    fn seen_with_rods(&self, l: [f32; 3], rod: f64) -> [f32; 3] {
        let w = self.rod_weight;
        let p = Spectrum::new(l[0] as f64, l[1] as f64, l[2] as f64);
        let mixed = p * (1.0 - w) + rod_colour(&self.from_xyz, rod) * w;
        [mixed.x as f32, mixed.y as f32, mixed.z as f32]
    }

    /// A whole picture (`width` × `height`, rows in order), as the eye sees it, through the
    /// display curve: `apply` of each pixel, except that the rod image is blurred by
    /// `rod_blur_px` first (the loss of acuity, `night_vision.rs`). RGB bytes, rows in order.
    pub fn picture(&self, pixels: &[[f32; 3]], width: u32, height: u32) -> Vec<u8> {
        self.seen_picture(pixels, width, height).into_iter().flat_map(|l| self.display_curve(l)).collect()
    }

    /// `seen` of every pixel of a picture, the rod image blurred by `rod_blur_px` (linear
    /// values, before the display curve).
    pub fn seen_picture(&self, pixels: &[[f32; 3]], width: u32, height: u32) -> Vec<[f32; 3]> {
        if self.rod_weight <= 0.0 || self.rod_blur_px <= 0.0 {
            return pixels.iter().map(|&l| self.seen(l)).collect();
        }
        let rods: Vec<f64> = pixels.iter().map(|&l| self.rod_luminance(l)).collect();
        let rods = gaussian_blur(&rods, width as usize, height as usize, self.rod_blur_px);
        pixels.iter().zip(rods).map(|(&l, rod)| self.seen_with_rods(l, rod)).collect()
    }

    pub fn apply(&self, l: [f32; 3]) -> [u8; 3] {
        self.display_curve(self.seen(l))
    }

    /// White balance, exposure, 1 − e^(−x) and the sRGB curve of a pixel already seen.
    fn display_curve(&self, l: [f32; 3]) -> [u8; 3] {
        let mut out = [0u8; 3];
        for c in 0..3 {
            let x = l[c] as f64 / self.white_point[c] * self.exposure;
            let y = 1.0 - (-x.max(0.0)).exp();
            out[c] = (srgb_encode(y) * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
        }
        out
    }
}

/// Linear sRGB (D65) to CIE XYZ (IEC 61966-2-1): the inverse of `spectrum::XYZ_TO_SRGB`.
pub const SRGB_TO_XYZ: Matrix3 = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];

/// Rec. 709 / sRGB luminance weights of linear R, G, B.
pub const REC709_LUMINANCE: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// The pixel coordinate of metering sample `k` of `n` across `size` pixels: the sample's centre,
/// (k + ½) size / n, rounded down (integer arithmetic, as the GPU meter computes it).
pub fn metering_coordinate(k: u32, n: u32, size: u32) -> u32 {
    (((2 * k as u64 + 1) * size as u64) / (2 * n as u64)).min(size as u64 - 1) as u32
}

/// The sRGB opto-electronic transfer function (IEC 61966-2-1).
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}
