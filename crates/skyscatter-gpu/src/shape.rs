//! Scene-shape specialisation: what the host can prove about a frame before it is drawn, given
//! to the shaders as pipeline-overridable constants so that the compiler drops the code no pixel
//! of that frame can reach.
//!
//! Why: GPUs emulated on CPUs (lavapipe, SwiftShader — the WebGPU of a browser without a GPU)
//! run shaders as SIMD with execution masks, so every branch costs as much taken or not. The
//! general light path (other bodies' eclipses, the planet's shadow with its penumbra, the
//! refracted fallback near the terminator) is several times the cost of the one table lookup a
//! daylit sky needs, and measured on lavapipe it made the sky-view table 9× slower than it has to
//! be. On a real GPU the branches are uniform and cheap; the constants cost nothing there.
//!
//! The camera model is one of these constants too: the three projections' trigonometry would
//! otherwise all run for every pixel.
//!
//! The constants only remove code that the scene provably never runs: a specialised pipeline
//! draws the same picture as the general one (tested in `tests/gpu_vs_cpu.rs`).

use crate::constants::*;
use glam::DVec3;
use skyscatter::scattering::LightSource;
use skyscatter::scene::{CameraModel, MultipleScatteringMode, Scene};

/// The scene facts the shaders are specialised on (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SceneShape {
    /// More than one body: light can cross other bodies (`filter_light_through_atmospheres`).
    /// False in a pass `Sunlight` proved clear of them (`sunlit`).
    pub several_bodies: bool,
    /// More than one light: the per-pixel pass tests more than one disc (`sky_view.wgsl`).
    pub several_lights: bool,
    /// Some shaded point may need more than its atmosphere's table for its sunlight (the
    /// transmittance LUT, or with refraction the traced refraction table inside the shell): the
    /// planet may block the sun (shadow, penumbra), the point may be outside the shell, or the
    /// scene asks for exact transmittance. False only where `Sunlight` proves otherwise.
    pub exact_light_paths: bool,
    /// One of the `MULTIPLE_SCATTERING_*` constants.
    pub multiple_scattering: u32,
    /// One of the `CAMERA_*` constants.
    pub camera_model: u32,
    /// The frame draws stars: the picture passes add the star radiance texture
    /// (`point_splats.wgsl`). Off, they read no texel, so a starless picture is what it was
    /// before there were stars, bit for bit, and costs nothing more.
    pub stars: bool,
    /// Some atmosphere glows (`Atmosphere::airglow` with light in a channel): the view marches
    /// add the layer's emission (`airglow.wgsl`). Off, a scene is bit for bit what it was
    /// before there was airglow on the GPU, and its marches run no more code.
    pub airglow: bool,
}

impl SceneShape {
    /// The general shape: every feature compiled in. The WGSL defaults are these values.
    pub const GENERAL: SceneShape = SceneShape {
        several_bodies: true,
        several_lights: true,
        exact_light_paths: true,
        multiple_scattering: MULTIPLE_SCATTERING_LUT,
        camera_model: CAMERA_PERSPECTIVE,
        stars: true,
        airglow: true,
    };

    /// The shape of `scene` lit by `lights` lights, seen through a `camera` camera, with every
    /// light path compiled in; no stars (`SkyRenderer::update_with` sets them where it has
    /// some to draw).
    pub fn of(scene: &Scene, lights: usize, camera: CameraModel) -> SceneShape {
        let multiple_scattering = match scene.render.multiple_scattering {
            MultipleScatteringMode::None => MULTIPLE_SCATTERING_NONE,
            MultipleScatteringMode::Approx => MULTIPLE_SCATTERING_APPROX,
            // `Reference` is refused by `validate_for_gpu`.
            _ => MULTIPLE_SCATTERING_LUT,
        };
        let camera_model = match camera {
            CameraModel::Perspective => CAMERA_PERSPECTIVE,
            CameraModel::Fisheye => CAMERA_FISHEYE,
            CameraModel::Equirect => CAMERA_EQUIRECT,
        };
        SceneShape {
            several_bodies: scene.bodies.len() > 1,
            several_lights: lights > 1,
            exact_light_paths: true,
            multiple_scattering,
            camera_model,
            stars: false,
            airglow: scene_glows(scene),
        }
    }

    /// This shape with the light paths reduced to the atmosphere's tables and no other body in
    /// their way: for a pass whose every shaded point `Sunlight` proved sunlit and clear of the
    /// other bodies (the table passes draw none of them).
    pub fn sunlit(self) -> SceneShape {
        SceneShape { exact_light_paths: false, several_bodies: false, ..self }
    }

    /// This shape for a pass that shoots no camera rays (its pipeline serves every camera).
    pub fn any_camera(self) -> SceneShape {
        SceneShape { camera_model: SceneShape::GENERAL.camera_model, ..self }
    }

    /// This shape for a pass that draws no picture pixels (its pipeline serves frames with and
    /// without stars).
    pub fn any_stars(self) -> SceneShape {
        SceneShape { stars: SceneShape::GENERAL.stars, ..self }
    }

    /// This shape for a pass that marches no view ray through an atmosphere (its pipeline
    /// serves frames with and without airglow).
    pub fn any_airglow(self) -> SceneShape {
        SceneShape { airglow: SceneShape::GENERAL.airglow, ..self }
    }

    /// The pipeline constants, by their WGSL names.
    pub fn constants(&self) -> [(&'static str, f64); 7] {
        [
            ("SEVERAL_BODIES", f64::from(u8::from(self.several_bodies))),
            ("SEVERAL_LIGHTS", f64::from(u8::from(self.several_lights))),
            ("EXACT_LIGHT_PATHS", f64::from(u8::from(self.exact_light_paths))),
            ("MULTIPLE_SCATTERING_MODE", f64::from(self.multiple_scattering)),
            ("CAMERA_MODEL", f64::from(self.camera_model)),
            ("STARS", f64::from(u8::from(self.stars))),
            ("AIRGLOW", f64::from(u8::from(self.airglow))),
        ]
    }

    /// The WGSL `override` declarations, defaulting to `GENERAL`, which every shader begins with
    /// after the constants.
    pub fn wgsl_overrides() -> String {
        let g = SceneShape::GENERAL;
        format!(
            "// Scene shape (skyscatter-gpu shape.rs), set per pipeline: defaults are the general shape.\n\
             override SEVERAL_BODIES: bool = {};\n\
             override SEVERAL_LIGHTS: bool = {};\n\
             override EXACT_LIGHT_PATHS: bool = {};\n\
             override MULTIPLE_SCATTERING_MODE: u32 = {}u;\n\
             override CAMERA_MODEL: u32 = {}u;\n\
             override STARS: bool = {};\n\
             override AIRGLOW: bool = {};\n",
            g.several_bodies,
            g.several_lights,
            g.exact_light_paths,
            g.multiple_scattering,
            g.camera_model,
            g.stars,
            g.airglow
        )
    }
}

/// Whether some atmosphere of `scene` has an airglow layer that emits in one of its channels
/// (`Airglow::zenith_radiance`, resolved for the scene's channels or a spectral batch's bins).
pub fn scene_glows(scene: &Scene) -> bool {
    scene
        .bodies
        .iter()
        .filter_map(|b| b.atmosphere.as_ref()?.airglow.as_ref())
        .any(|g| g.zenith_radiance.max_element() > 0.0)
}

/// Where the atmosphere's table alone gives the light of a LUT-path frame.
///
/// With refraction, `body_light_transmittance` answers every point inside the shell from the
/// refraction table (`refracted_sunlight_inside`), shadow and penumbra included: every point of
/// a LUT-path frame qualifies, for a sun at any distance. Without, it takes its transmittance-LUT
/// branch at every point inside the shell that sees the sun's centre above its horizon (zenith
/// angle < 90°), where the planet cannot block the sun. With one body and a parallel sun, a
/// point at central angle θ from the camera, in the vertical plane of azimuth φ from the sun,
/// has cos z' = cos θ cos z + sin θ cos φ sin z (z the sun's zenith angle at the camera), which
/// over θ ∈ [0, θ_max] is least at an end. `HORIZON_MARGIN` keeps f32 round-off clear of 90°.
///
/// Other bodies filter a light only where they cover part of its disc
/// (`filter_light_through_bodies`: `covered_fraction` is exactly 0 beyond α_s + α_b, and the
/// spread shadow is gated by the same test). For an airless body at distance D from the camera,
/// seen `separation` from a light, a point within ρ of the camera sees the body's centre moved
/// by at most asin(ρ/D), the light's (a sun at distance D_L) by asin(ρ/D_L), and the body no
/// larger than asin(R/(D − ρ)): if the separation still exceeds α_s plus all that, the filters
/// are 1 at every such point and the pass needs no other body (the night sky with the Moon
/// up, the day sky with the Moon far from the Sun). Bodies with an atmosphere of their own bend
/// light round them and are never proven clear.
#[derive(Clone, Copy, Debug)]
pub struct Sunlight {
    /// Each light's zenith angle at the camera (`light_count` of them; unused with refraction,
    /// the only case that admits a sun at a finite distance). units: rad.
    zeniths: [f64; MAX_LIGHTS],
    light_count: usize,
    /// acos(R_p / r_c) + acos(R_p / R_a): the farthest point of a view ray that grazes the
    /// ground and climbs to the top of the shell. units: rad.
    ray_reach: f64,
    bottom_radius: f64,
    /// The atmosphere refracts: the refraction table serves every point inside the shell.
    refraction: bool,
    /// The camera's distance from the planet's centre plus the shell's radius: no point of the
    /// shell is farther from the camera. units: m.
    shell_reach_m: f64,
    /// How far from the camera every other body is proven clear of every light (infinite with
    /// one body; 0 where some body may be in the way anywhere). units: m.
    clear_within_m: f64,
}

impl Sunlight {
    /// The frame's geometry, or None where the tables never serve every point: a sun at a finite
    /// distance without refraction, the camera outside the shell, exact transmittance asked
    /// for, or another body with an atmosphere.
    pub fn of(scene: &Scene, lights: &[LightSource], camera: DVec3) -> Option<Sunlight> {
        let (body, others) = scene.bodies.split_first()?;
        let atmosphere = body.atmosphere.as_ref()?;
        let refraction = atmosphere.refraction.is_some();
        if lights.len() > MAX_LIGHTS || scene.render.exact_transmittance {
            return None;
        }
        if lights.iter().any(|l| l.position.is_some() && !refraction) {
            return None;
        }
        let rel = camera - body.centre_m;
        let r_c = rel.length();
        let (r_p, r_a) = (atmosphere.bottom_radius, atmosphere.top_radius);
        if !(r_c > 0.0 && r_c < r_a) {
            return None;
        }
        let mut zeniths = [0.0; MAX_LIGHTS];
        for (z, light) in zeniths.iter_mut().zip(lights) {
            *z = (rel.dot(light.direction_from(camera)) / r_c).clamp(-1.0, 1.0).acos();
        }
        let mut clear_within_m = f64::INFINITY;
        for (j, other) in others.iter().enumerate() {
            if other.atmosphere.is_some() {
                return None;
            }
            for light in lights.iter().filter(|l| l.emitter != Some(j + 1)) {
                clear_within_m = clear_within_m.min(clear_reach(light, other.centre_m, other.radius_m, camera));
            }
        }
        let ground_reach = (r_p / r_c.max(r_p)).acos();
        Some(Sunlight {
            zeniths,
            light_count: lights.len(),
            ray_reach: ground_reach + (r_p / r_a).acos(),
            bottom_radius: r_p,
            refraction,
            shell_reach_m: r_c + r_a,
            clear_within_m,
        })
    }

    /// Whether points up to `reach` from the camera at azimuth cos φ ≥ `cos_phi` from the first
    /// light (any azimuth for the others) all see every light above their horizon.
    fn sunlit(&self, reach: f64, cos_phi: f64) -> bool {
        if self.refraction {
            return true;
        }
        self.zeniths[..self.light_count].iter().enumerate().all(|(l, &zenith)| {
            let (sin_z, cos_z) = zenith.sin_cos();
            let cos_phi = if l == 0 { cos_phi } else { -1.0 };
            let far = reach.cos() * cos_z + reach.sin() * cos_phi * sin_z;
            cos_z.min(far) > HORIZON_MARGIN.sin()
        })
    }

    /// The aerial-perspective froxels, out to `distance_m` from the camera (a chord of that
    /// length spans at most 2 asin(D / 2R_p)).
    pub fn froxels_sunlit(&self, distance_m: f64) -> bool {
        let reach = 2.0 * (distance_m / (2.0 * self.bottom_radius)).min(1.0).asin();
        distance_m <= self.clear_within_m && self.sunlit(reach.min(self.ray_reach), -1.0)
    }

    /// The first column of a `width`-column sky-view LUT whose view rays may reach a point that
    /// does not see a light, or that another body may shade: the columns before it need only the
    /// table. With one light, column i of the half table holds cos φ = 1 − 2 (i/(width − 1))²,
    /// decreasing with i (`mu_cos_phi_from_sky_view_uv`); with several, the full table's columns
    /// are all or none.
    pub fn sky_view_exact_from_column(&self, width: u32) -> u32 {
        if self.shell_reach_m > self.clear_within_m {
            return 0;
        }
        if self.light_count > 1 {
            return if self.sunlit(self.ray_reach, -1.0) { width } else { 0 };
        }
        let last = width.saturating_sub(1).max(1) as f64;
        (0..width).find(|&i| !self.sunlit(self.ray_reach, 1.0 - 2.0 * (i as f64 / last).powi(2))).unwrap_or(width)
    }
}

/// The distance from `camera` within which an airless sphere (centre, radius) covers no part of
/// `light`'s disc at any point (see `Sunlight`): the largest ρ with
/// asin(R/(D − ρ)) + asin(ρ/D) + asin(ρ/D_L) ≤ separation − α_s − `CLEARANCE_MARGIN`, found by
/// bisection (the left side grows with ρ). units: m.
fn clear_reach(light: &LightSource, centre: DVec3, radius: f64, camera: DVec3) -> f64 {
    let to_body = centre - camera;
    let d = to_body.length();
    let d_light = light.position.map_or(f64::INFINITY, |p| (p - camera).length());
    let separation = to_body.angle_between(light.direction_from(camera));
    let budget = separation - light.angular_radius - CLEARANCE_MARGIN;
    let spread = |rho: f64| (radius / (d - rho)).asin() + (rho / d).asin() + (rho / d_light).min(1.0).asin();
    let far = (d - radius).min(d_light);
    // False for NaN too: a degenerate geometry is never proven clear.
    let clear_at_camera = d > radius && spread(0.0) <= budget;
    if !clear_at_camera {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, far);
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if spread(mid) <= budget {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Angle kept between a light's disc and another body's before that body is left out of a
/// pass's light paths. units: rad (0.5°, far above f32 round-off of directions, 1e-7 rad).
pub const CLEARANCE_MARGIN: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Angle kept between the sun and any shaded point's horizon before the light paths are
/// specialised away. units: rad (0.5°, far above f32 round-off of directions, 1e-7 rad).
pub const HORIZON_MARGIN: f64 = 0.5 * std::f64::consts::PI / 180.0;

#[cfg(test)]
mod tests {
    use super::*;
    use skyscatter::presets;
    use skyscatter::render::CameraRig;

    fn sunlight(name: &str, sun_elevation_deg: f64) -> Option<Sunlight> {
        let mut scene = presets::scene(name).unwrap();
        scene.suns[0].elevation_deg = sun_elevation_deg;
        let lights = skyscatter::lit_bodies::scene_lights(&scene);
        Sunlight::of(&scene, &lights, CameraRig::from_scene(&scene).position)
    }

    #[test]
    fn a_daylit_ground_sky_needs_only_the_table() {
        // From Earth's ground the view rays reach acos(6360/6460) = 10.1° from the camera, so a
        // sun 30° up lights all of them.
        let s = sunlight("earth", 30.0).unwrap();
        assert_eq!(s.sky_view_exact_from_column(SKY_VIEW_LUT_WIDTH as u32), SKY_VIEW_LUT_WIDTH as u32);
        assert!(s.froxels_sunlit(f64::from(AERIAL_PERSPECTIVE_DISTANCE_M)));
    }

    #[test]
    fn a_low_sun_needs_the_exact_paths_only_away_from_it() {
        // Sun 5° up: the rays toward the sun's side stay sunlit (cos z' ≥ cos θ cos z > 0 for
        // cos φ ≥ 0), the ones away from it reach the night side near the top of the shell.
        // (Straight rays: `earth-reference` has no refraction.)
        let s = sunlight("earth-reference", 5.0).unwrap();
        let w = SKY_VIEW_LUT_WIDTH as u32;
        let split = s.sky_view_exact_from_column(w);
        let half = ((w - 1) as f64 * 0.5f64.sqrt()) as u32; // cos φ = 0
        assert!(split > half && split < w, "split {split} of {w}");
        let set = sunlight("earth-reference", -1.0).unwrap();
        assert_eq!(set.sky_view_exact_from_column(w), 0);
        assert!(!set.froxels_sunlit(f64::from(AERIAL_PERSPECTIVE_DISTANCE_M)));
    }

    #[test]
    fn a_refracting_atmosphere_needs_only_its_table_inside_the_shell() {
        // The refraction table covers every sun position inside the shell, night side included.
        let w = SKY_VIEW_LUT_WIDTH as u32;
        for sun in [30.0, 5.0, -1.0, -12.0] {
            let s = sunlight("earth", sun).unwrap();
            assert_eq!(s.sky_view_exact_from_column(w), w, "sun {sun}°");
            assert!(s.froxels_sunlit(f64::from(AERIAL_PERSPECTIVE_DISTANCE_M)));
        }
    }

    #[test]
    fn only_a_glowing_atmosphere_compiles_the_airglow_in() {
        let shape = |s: &skyscatter::Scene| SceneShape::of(s, 1, CameraModel::Fisheye).airglow;
        assert!(!shape(&presets::scene("earth").unwrap()));
        let night = presets::scene("earth-night").unwrap();
        assert!(shape(&night));
        // A layer that is dark in every channel draws nothing: compiled out.
        let mut dark = night.clone();
        let glow = dark.bodies[0].atmosphere.as_mut().unwrap().airglow.as_mut().unwrap();
        glow.zenith_radiance = skyscatter::units::Spectrum::ZERO;
        assert!(!shape(&dark));
    }

    #[test]
    fn space_views_and_eclipses_are_never_specialised() {
        assert!(sunlight("earth-orbit", 30.0).is_none());
        assert!(sunlight("lunar-eclipse", 30.0).is_none());
        // The Moon in front of the Sun: it shades the air round the camera, so no column and no
        // froxel leaves it out.
        let eclipse = preset_sunlight("solar-eclipse").unwrap();
        assert_eq!(eclipse.sky_view_exact_from_column(2 * SKY_VIEW_LUT_WIDTH as u32), 0);
        assert!(!eclipse.froxels_sunlit(f64::from(AERIAL_PERSPECTIVE_DISTANCE_M)));
    }

    fn preset_sunlight(name: &str) -> Option<Sunlight> {
        let scene = presets::scene(name).unwrap();
        let lights = skyscatter::lit_bodies::scene_lights(&scene);
        Sunlight::of(&scene, &lights, CameraRig::from_scene(&scene).position)
    }

    #[test]
    fn a_moon_far_from_the_sun_and_several_suns_need_only_the_table() {
        // `earth-moonlit`: the Moon 40° up is a body and a light, the Sun 30° below the
        // horizon; the Moon is 150° from the Sun, far beyond the 2.5° of parallax and size a
        // point of the shell could see it move by. `binary-sunset`: two suns, no other body.
        let full = 2 * SKY_VIEW_LUT_WIDTH as u32;
        for name in ["earth-moonlit", "binary-sunset"] {
            let s = preset_sunlight(name).unwrap();
            assert_eq!(s.sky_view_exact_from_column(full), full, "{name}");
            assert!(s.froxels_sunlit(f64::from(AERIAL_PERSPECTIVE_DISTANCE_M)), "{name}");
        }
    }

    #[test]
    fn the_clear_reach_is_where_the_moon_touches_the_sun() {
        // A Moon (radius 1737 km) at 384 400 km, 3° from a parallel sun of radius 0.267°: the
        // reach ρ solves asin(R/(D − ρ)) + asin(ρ/D) = 3° − 0.267° − 0.5°, and a point that far
        // off toward the Sun's side of the line of sight sees the Moon's limb touch the Sun's
        // margin.
        let deg = std::f64::consts::PI / 180.0;
        let (d, radius, alpha) = (384_400e3, 1_737e3, 0.267 * deg);
        let sun = LightSource {
            direction: DVec3::new((3.0 * deg).sin(), 0.0, (3.0 * deg).cos()),
            angular_radius: alpha,
            irradiance: skyscatter::units::Spectrum::splat(1.0),
            position: None,
            limb_darkening: skyscatter::solar_disc::LimbDarkening::solar([680.0, 550.0, 440.0]),
            emitter: None,
        };
        let rho = clear_reach(&sun, DVec3::new(0.0, 0.0, d), radius, DVec3::ZERO);
        let budget = 3.0 * deg - alpha - CLEARANCE_MARGIN;
        let used = (radius / (d - rho)).asin() + (rho / d).asin();
        assert!((used - budget).abs() < 1e-12, "ρ = {rho} m uses {used} of {budget} rad");
        assert!(rho > 1.0e6 && rho < 2.0e7, "ρ = {rho} m");
        // Nothing is clear where the discs already overlap from the camera.
        let touching = LightSource { direction: DVec3::Z, ..sun };
        assert_eq!(clear_reach(&touching, DVec3::new(0.0, 0.0, d), radius, DVec3::ZERO), 0.0);
    }
}
