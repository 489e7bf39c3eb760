//! Host mirrors of the WGSL structs in `shaders/types.wgsl`, and their filling from a scene.
//!
//! Every struct is `#[repr(C)]` with explicit padding so that its bytes are the WGSL uniform
//! layout; `tests/layout.rs` compares each member's offset and each struct's size with naga's
//! layout of `types.wgsl`. Positions are made relative to a frame origin (the camera) in f64
//! before they are rounded to f32.

use crate::constants::*;
use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use skyscatter::density::DensityProfile as CoreDensity;
use skyscatter::lut::SkyViewAzimuth;
use skyscatter::phase::PhaseFunction as CorePhase;
use skyscatter::reflectance::Reflectance;
use skyscatter::render::{CameraRig, SkyView};
use skyscatter::scattering::LightSource;
use skyscatter::scene::{MultipleScatteringMode, Scene};
use skyscatter::Error;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DensityProfile {
    pub params: [f32; 4],
    pub kind: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PhaseFunction {
    pub g: [f32; 4],
    pub kind: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Constituent {
    pub density: DensityProfile,
    pub scattering: [f32; 4],
    pub absorption: [f32; 4],
    pub phase: PhaseFunction,
    /// xyz: the phase function's mean cosine ḡ (`PhaseFunction::mean_cosine`).
    pub mean_cosine: [f32; 4],
    /// xyz: the λ₂ with which it passes on a quadrupole (`PhaseFunction::quadrupole_transfer`).
    pub quadrupole_transfer: [f32; 4],
    /// xyz: the share f of its scattering that stays in the sun's beam, its forward peak
    /// (`PhaseFunction::forward_peak`).
    pub forward_peak: [f32; 4],
    /// xyz: the value its phase is clipped at to take the peak out
    /// (`PhaseFunction::forward_peak_clip`; f32::MAX for none). units: sr⁻¹.
    pub forward_peak_clip: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Refraction {
    /// N₀ = n − 1 at the ground. units: 1.
    pub refractivity_at_ground: f32,
    /// units: m.
    pub scale_height: f32,
    /// ρ = n r at the ground and at the top of the shell (`RefractionTable`). units: m.
    pub rho_ground: f32,
    pub rho_top: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ApproximateMultipleScattering {
    pub min_scattering: f32,
    pub min_light_transmittance: f32,
    pub gain: f32,
    pub height_exponent: f32,
    pub light_tint: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Atmosphere {
    /// units: m.
    pub bottom_radius: f32,
    /// units: m.
    pub top_radius: f32,
    pub constituent_count: u32,
    pub has_refraction: u32,
    pub refraction: Refraction,
    pub approximate_multiple_scattering: ApproximateMultipleScattering,
    pub vertical_scattering_optical_depth: [f32; 4],
    pub constituents: [Constituent; MAX_CONSTITUENTS],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Body {
    /// xyz: centre relative to the frame origin (m); w: radius (m).
    pub centre: [f32; 4],
    pub albedo: [f32; 4],
    pub has_atmosphere: u32,
    /// `REFLECTANCE_LAMBERT` or `REFLECTANCE_LUNAR` (`reflectance::Reflectance`).
    pub reflectance: u32,
    pub pad1: u32,
    pub pad2: u32,
    pub atmosphere: Atmosphere,
    /// The atmosphere's airglow layer (zero without one). Beside the atmosphere, not in it: the
    /// atmosphere tables are keyed on the atmosphere's bytes (`atmosphere_tables_key`) and no
    /// table depends on the airglow, so a changed glow rebuilds none.
    pub airglow: Airglow,
}

/// `airglow::Airglow`, resolved: the tent's heights and the zenith radiance per channel.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Airglow {
    /// xyz: the tent's bottom, peak and top heights above the ground; w: its column
    /// ∫ρ dh = (top − bottom)/2, 0 for a body without airglow. units: m.
    pub heights: [f32; 4],
    /// xyz: the layer's radiance at the zenith above the air per channel (`Airglow::
    /// zenith_radiance`). units: W m⁻² sr⁻¹ nm⁻¹. domain: ≥ 0.
    pub zenith_radiance: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Light {
    /// xyz: toward the sun; w: angular radius (rad).
    pub direction: [f32; 4],
    /// xyz: irradiance; w: cos(angular radius).
    pub irradiance: [f32; 4],
    /// xyz: E/Ω; w: 1 for a sun at a finite position.
    pub disc_radiance: [f32; 4],
    /// xyz: frame-relative position (m) of a nearby sun; w: the body whose reflected light it
    /// is (`LightSource::emitter`), MAX_BODIES for a sun.
    pub position: [f32; 4],
    pub limb_darkening: LimbDarkening,
}

/// `solar_disc::LimbDarkening`: a_k per channel in xyz.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct LimbDarkening {
    pub coefficients: [[f32; 4]; 6],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Camera {
    /// xyz: view direction; w: field of view (rad).
    pub forward: [f32; 4],
    /// xyz: the picture's right; w: tan(fov/2), a perspective image plane's half width.
    pub right: [f32; 4],
    pub up: [f32; 4],
    pub width: u32,
    pub height: u32,
    /// The star radiance texture's value per unit of radiance (`Resource::StarRadiance`), a
    /// power of two chosen per frame (`STAR_RADIANCE_PEAK_LOG2`); 1 where there are no stars.
    /// units: (W m⁻² sr⁻¹ nm⁻¹)⁻¹. domain: 2^k, finite.
    pub star_radiance_scale: f32,
    /// (The camera model is the pipeline constant `CAMERA_MODEL`: `SceneShape`.)
    pub pad1: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SkyViewFrame {
    /// xyz: local zenith at the camera; w: the camera's distance r to the centre (m).
    pub up: [f32; 4],
    /// xyz: toward the reference light (`render::sky_view_reference_light`), horizontal: φ = 0.
    pub light_horizontal: [f32; 4],
    /// xyz: up × `light_horizontal` (φ = +90°); w: 1 for a full-azimuth table
    /// (`lut::SkyViewAzimuth::Full`), 0 for a half one.
    pub light_side: [f32; 4],
    /// x: the horizon's zenith angle π − β, y: its dip β (rad; `lut::SkyViewHorizon`), z, w: 0.
    /// The frame's, so a pixel's table coordinates take no acos of the camera's radius.
    pub horizon: [f32; 4],
    /// Each light's disc as the camera sees it (all zero for a lit body's light or with the
    /// discs off: its reach is 0, so no direction tests it).
    pub discs: [ApparentDisc; MAX_LIGHTS],
}

/// `skyscatter::refraction::ApparentDisc` (its limb darkening is the light's own).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ApparentDisc {
    /// xyz: where the disc's centre is seen; w: sin α.
    pub centre: [f32; 4],
    /// xyz: unit vector toward the zenith, perpendicular to the centre; w: the stretch 1 + δ′.
    pub vertical: [f32; 4],
    /// xyz: radiance at the disc's centre (units: irradiance sr⁻¹); w: the squared chord
    /// 4 sin²(reach/2) within which a direction may see the disc (`ApparentDisc::reach`).
    pub centre_radiance: [f32; 4],
}

/// How `apply_aerial_perspective` turns a depth value into a distance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DepthProjection {
    /// Near plane. units: m. domain: > 0.
    pub near: f32,
    /// Far plane. units: m. domain: > near, or +∞ (infinite projection).
    pub far: f32,
    /// 1 for reversed depth (near → 1, far → 0), 0 for standard (near → 0, far → 1).
    pub reversed: u32,
    /// Far distance of the aerial-perspective froxels. units: m.
    pub aerial_perspective_distance: f32,
}

impl Default for DepthProjection {
    fn default() -> Self {
        Self { near: 0.1, far: f32::INFINITY, reversed: 1, aerial_perspective_distance: AERIAL_PERSPECTIVE_DISTANCE_M }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SceneUniforms {
    pub camera: Camera,
    pub sky_view: SkyViewFrame,
    pub depth: DepthProjection,
    pub body_count: u32,
    pub light_count: u32,
    pub view_steps: u32,
    /// See `types.wgsl`; set by `SkyRenderer::update_with`.
    pub sky_view_exact_from_column: u32,
    pub sun_disc: u32,
    pub exact_transmittance: u32,
    pub ray_count: u32,
    /// 1: light the ground with the sky-irradiance table (`RenderSettings::lights_ground_with_sky`:
    /// never in `none`, which is single scattering).
    pub ground_sky_irradiance: u32,
    /// xyz: the sky's uniform light beyond every atmosphere (`Context::sky_background`, the
    /// stars' `background_s10`), added through the transmittance where a ray leaves into space;
    /// zero without stars. units: W m⁻² sr⁻¹ nm⁻¹.
    pub sky_background: [f32; 4],
    pub bodies: [Body; MAX_BODIES],
    pub lights: [Light; MAX_LIGHTS],
}

/// `Star` of `types.wgsl`: one star of `skyscatter::stars::SeenStar` in f32, an instance of the
/// point-splat pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Star {
    /// xyz: where it is seen (scene frame, unit, refraction included).
    pub direction: [f32; 4],
    /// xyz: its irradiance per channel at the camera. units: W m⁻² nm⁻¹.
    pub irradiance: [f32; 4],
}

impl From<&skyscatter::stars::SeenStar> for Star {
    fn from(s: &skyscatter::stars::SeenStar) -> Self {
        Self { direction: v4(s.direction, 0.0), irradiance: v4(s.irradiance, 0.0) }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Ray {
    pub origin: [f32; 4],
    pub direction: [f32; 4],
}

fn v4(v: DVec3, w: f32) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w]
}

fn density_profile(p: &CoreDensity) -> DensityProfile {
    let (kind, params) = match *p {
        CoreDensity::Constant => (PROFILE_CONSTANT, [0.0; 3]),
        CoreDensity::Exponential { scale_height_m } => (PROFILE_EXPONENTIAL, [scale_height_m, 0.0, 0.0]),
        CoreDensity::Tent { bottom_m, peak_m, top_m } => (PROFILE_TENT, [bottom_m, peak_m, top_m]),
        CoreDensity::NormalisedExponential { k } => (PROFILE_NORMALISED_EXPONENTIAL, [k, 0.0, 0.0]),
        CoreDensity::NormalisedMie { k } => (PROFILE_NORMALISED_MIE, [k, 0.0, 0.0]),
    };
    DensityProfile {
        params: [params[0] as f32, params[1] as f32, params[2] as f32, 0.0],
        kind,
        pad0: 0,
        pad1: 0,
        pad2: 0,
    }
}

fn phase_function(p: &CorePhase) -> PhaseFunction {
    let (kind, g) = match p {
        CorePhase::Isotropic => (PHASE_ISOTROPIC, DVec3::ZERO),
        CorePhase::Rayleigh => (PHASE_RAYLEIGH, DVec3::ZERO),
        CorePhase::HenyeyGreenstein { g } => (PHASE_HENYEY_GREENSTEIN, *g),
        CorePhase::CornetteShanks { g } => (PHASE_CORNETTE_SHANKS, *g),
    };
    PhaseFunction { g: v4(g, 0.0), kind, pad0: 0, pad1: 0, pad2: 0 }
}

fn atmosphere(a: &skyscatter::atmosphere::Atmosphere) -> Atmosphere {
    let mut out = Atmosphere::zeroed();
    out.bottom_radius = a.bottom_radius as f32;
    out.top_radius = a.top_radius as f32;
    out.constituent_count = a.constituents.len() as u32;
    if let (Some(r), Some(table)) = (&a.refraction, a.refraction_table()) {
        out.has_refraction = 1;
        out.refraction = Refraction {
            refractivity_at_ground: r.refractivity_at_ground as f32,
            scale_height: r.scale_height_m as f32,
            rho_ground: table.rho_ground as f32,
            rho_top: table.rho_top as f32,
        };
    }
    let m = &a.approximate_multiple_scattering;
    out.approximate_multiple_scattering = ApproximateMultipleScattering {
        min_scattering: m.min_scattering as f32,
        min_light_transmittance: m.min_light_transmittance as f32,
        gain: m.gain as f32,
        height_exponent: m.height_exponent as f32,
        light_tint: m.light_tint as f32,
        pad0: 0.0,
        pad1: 0.0,
        pad2: 0.0,
    };
    out.vertical_scattering_optical_depth =
        v4(a.vertical_scattering_optical_depth(), a.mean_scattering_height() as f32);
    for (slot, c) in out.constituents.iter_mut().zip(&a.constituents) {
        *slot = Constituent {
            density: density_profile(&c.density),
            scattering: v4(skyscatter::atmosphere::Atmosphere::constituent_scattering(c), 0.0),
            absorption: v4(c.absorption, 0.0),
            phase: phase_function(&c.phase),
            mean_cosine: v4(c.phase.mean_cosine(), 0.0),
            quadrupole_transfer: v4(c.phase.quadrupole_transfer(), 0.0),
            forward_peak: v4(c.phase.forward_peak(), 0.0),
            forward_peak_clip: v4(
                c.phase.forward_peak_clip().min(skyscatter::units::Spectrum::splat(f32::MAX as f64)),
                0.0,
            ),
        };
    }
    out
}

fn airglow(a: &skyscatter::airglow::Airglow) -> Airglow {
    Airglow {
        heights: [a.bottom_m as f32, a.peak_m as f32, a.top_m as f32, (0.5 * (a.top_m - a.bottom_m)) as f32],
        zenith_radiance: v4(a.zenith_radiance, 0.0),
    }
}

/// Check what the GPU adds to `Scene::validate`: how many bodies and suns fit its tables.
pub fn validate_for_gpu(scene: &Scene, lights: &[LightSource]) -> Result<(), Error> {
    scene.validate()?;
    if scene.bodies.len() > MAX_BODIES {
        return Err(Error::invalid(
            "bodies",
            format!("{} entries", scene.bodies.len()),
            format!("at most {MAX_BODIES} bodies with --gpu"),
        ));
    }
    #[allow(unreachable_patterns)]
    match scene.render.multiple_scattering {
        MultipleScatteringMode::None | MultipleScatteringMode::Approx | MultipleScatteringMode::Lut => {}
        other => {
            return Err(Error::invalid(
                "render.multiple_scattering",
                other,
                "none, approx or lut with --gpu (the GPU has no other mode)",
            ));
        }
    }
    if lights.len() > MAX_LIGHTS {
        return Err(Error::invalid(
            "suns",
            format!("{} entries", lights.len()),
            format!("at most {MAX_LIGHTS} lights (suns, and lit bodies above render.light_threshold) with --gpu"),
        ));
    }
    Ok(())
}

/// Fill the uniforms for `scene`, seen by `rig`, lit by `lights`, in the frame whose origin is
/// `origin` (scene frame, m): the camera's position for pictures, the scene origin for rays.
pub fn scene_uniforms(
    scene: &Scene,
    rig: &CameraRig,
    lights: &[LightSource],
    origin: DVec3,
    depth: DepthProjection,
) -> SceneUniforms {
    let mut u = SceneUniforms::zeroed();
    u.camera = Camera {
        forward: v4(rig.forward, rig.fov as f32),
        // w: tan(fov/2), the perspective image plane's half width, once per frame for every
        // pixel's ray.
        right: v4(rig.right, (0.5 * rig.fov).tan() as f32),
        up: v4(rig.up, 0.0),
        width: rig.width,
        height: rig.height,
        // Set by `SkyRenderer::update_with` for a frame with stars.
        star_radiance_scale: 1.0,
        pad1: 0,
    };
    u.depth = depth;
    u.body_count = scene.bodies.len().min(MAX_BODIES) as u32;
    u.light_count = lights.len().min(MAX_LIGHTS) as u32;
    u.view_steps = scene.render.view_steps;
    u.sun_disc = scene.render.sun_disc as u32;
    u.exact_transmittance = scene.render.exact_transmittance as u32;
    u.ground_sky_irradiance = scene.render.lights_ground_with_sky() as u32;
    // As `Context::sky_background`.
    let background = scene.stars.as_ref().map_or(DVec3::ZERO, |s| s.background_radiance(scene.wavelengths_nm));
    u.sky_background = v4(background, 0.0);
    for (slot, b) in u.bodies.iter_mut().zip(&scene.bodies) {
        slot.centre = v4(b.centre_m - origin, b.radius_m as f32);
        slot.albedo = v4(b.albedo, 0.0);
        slot.reflectance = match b.reflectance {
            Reflectance::Lambert => REFLECTANCE_LAMBERT,
            Reflectance::Lunar => REFLECTANCE_LUNAR,
        };
        if let Some(a) = &b.atmosphere {
            slot.has_atmosphere = 1;
            slot.atmosphere = atmosphere(a);
            if let Some(glow) = &a.airglow {
                slot.airglow = airglow(glow);
            }
        }
    }
    for (slot, l) in u.lights.iter_mut().zip(lights) {
        slot.direction = v4(l.direction, l.angular_radius as f32);
        slot.irradiance = v4(l.irradiance, l.angular_radius.cos() as f32);
        slot.disc_radiance = v4(l.disc_radiance(), if l.position.is_some() { 1.0 } else { 0.0 });
        // w: the body the light comes from (`LightSource::emitter`), MAX_BODIES for a sun.
        let emitter = l.emitter.unwrap_or(MAX_BODIES) as f32;
        slot.position = v4(l.position.map_or(DVec3::ZERO, |p| p - origin), emitter);
        slot.limb_darkening = LimbDarkening { coefficients: l.limb_darkening.coefficients.map(|a| v4(a, 0.0)) };
    }
    // The sky-view frame of body 0, as `SkyView::build` makes it.
    if let (Some(b), false) = (scene.bodies.first(), lights.is_empty()) {
        let rel = origin - b.centre_m;
        let r = rel.length();
        if r > 0.0 {
            let up = rel / r;
            let bottom_radius = b.atmosphere.as_ref().map_or(b.radius_m, |a| a.bottom_radius);
            let reference =
                &lights[skyscatter::render::sky_view_reference_light(b.centre_m, bottom_radius, lights, origin)];
            let (light_horizontal, light_side) =
                skyscatter::render::horizontal_frame(up, reference.direction_from(origin));
            let full = SkyView::azimuth_of(scene.bodies.len(), lights.len()) == SkyViewAzimuth::Full;
            u.sky_view.up = v4(up, r as f32);
            u.sky_view.light_horizontal = v4(light_horizontal, 0.0);
            u.sky_view.light_side = v4(light_side, if full { 1.0 } else { 0.0 });
            let horizon = skyscatter::lut::SkyViewHorizon::at(bottom_radius, r);
            u.sky_view.horizon = [horizon.zenith_angle as f32, horizon.dip as f32, 0.0, 0.0];
            let table = b.atmosphere.as_ref().and_then(|a| a.refraction_table());
            for (slot, l) in u.sky_view.discs.iter_mut().zip(lights) {
                if l.emitter.is_some() || !scene.render.sun_disc {
                    continue;
                }
                let disc = skyscatter::refraction::ApparentDisc::seen_from(
                    table,
                    rel,
                    l.direction_from(origin),
                    l.angular_radius,
                    l.disc_radiance(),
                    &l.limb_darkening,
                );
                *slot = ApparentDisc {
                    centre: v4(disc.centre, disc.sin_angular_radius as f32),
                    vertical: v4(disc.vertical, disc.stretch as f32),
                    centre_radiance: v4(disc.centre_radiance, (2.0 * (0.5 * disc.reach()).sin()).powi(2) as f32),
                };
            }
        }
    }
    u
}

/// `ToneMap` of `tone_map.wgsl`: the core's `ToneMap` for a display target (`record_display`,
/// the web viewer's display pass).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ToneMap {
    /// xyz: the white point (the sun's colour, mean 1).
    pub white_point: [f32; 4],
    /// x: the curve's input per unit radiance; y: 1 where automatic exposure meters x (on the
    /// host's word: `record_display`, `record_picture_meter`); z: the fixed exposure, which
    /// metering falls back on where no sample is lit.
    pub exposure: [f32; 4],
    /// Night vision: the rows of the pixel's XYZ matrix (xyz).
    pub to_xyz: [[f32; 4]; 3],
    /// xyz: the rod image's pixel value per unit scotopic luminance (`rod_colour` of the
    /// tone map's white scale).
    pub rod_colour: [f32; 4],
    /// x: the rod image's share 1 − m; y: the mode, 0 off, 1 auto (the meter settles x), 2 on;
    /// z: the angle between pixels (degrees); w: the rod image's blur σ in pixels, which the
    /// meter settles (`ToneMap::adapted`; 0: none).
    pub night_vision: [f32; 4],
}

impl From<&skyscatter::render::ToneMap> for ToneMap {
    fn from(t: &skyscatter::render::ToneMap) -> Self {
        let w = t.white_point;
        let e = t.exposure as f32;
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        let row = |r: [f64; 3]| [r[0] as f32, r[1] as f32, r[2] as f32, 0.0];
        let rod = skyscatter::night_vision::rod_colour(&t.from_xyz, t.rod_white_scale);
        let mode = match t.night_vision {
            skyscatter::night_vision::NightVision::Off => 0.0,
            skyscatter::night_vision::NightVision::Auto => 1.0,
            skyscatter::night_vision::NightVision::On => 2.0,
        };
        Self {
            white_point: [w.x as f32, w.y as f32, w.z as f32, 0.0],
            exposure: [e, flag(t.auto_exposure), e, 0.0],
            to_xyz: t.to_xyz.map(row),
            rod_colour: row(rod.to_array()),
            night_vision: [t.rod_weight as f32, mode, t.pixel_pitch_deg as f32, t.rod_blur_px as f32],
        }
    }
}

/// `EnvironmentParams` of `types.wgsl`: one step of `SkyRenderer::record_environment`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct EnvironmentParams {
    pub size: u32,
    pub source_size: u32,
    pub source_levels: u32,
    pub samples: u32,
    pub alpha: f32,
    pub up_z: u32,
    pub face: u32,
    pub broad_alpha: f32,
    pub broad_level: u32,
    /// The first row written (prefilter steps write a band of rows).
    pub row: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// (size, [(member, offset)]) of a `#[repr(C)]` struct, for the layout test.
macro_rules! host_layout {
    ($t:ident: $($f:ident),* $(,)?) => {
        (stringify!($t), std::mem::size_of::<$t>(), vec![$((stringify!($f), std::mem::offset_of!($t, $f))),*])
    };
}

/// Every host struct that mirrors a WGSL struct: (WGSL name, size, members with offsets). The
/// layout test checks each against naga's layout of `types.wgsl`.
pub fn host_layouts() -> Vec<(&'static str, usize, Vec<(&'static str, usize)>)> {
    vec![
        host_layout!(DensityProfile: params, kind, pad0, pad1, pad2),
        host_layout!(PhaseFunction: g, kind, pad0, pad1, pad2),
        host_layout!(Constituent: density, scattering, absorption, phase, mean_cosine, quadrupole_transfer, forward_peak, forward_peak_clip),
        host_layout!(Refraction: refractivity_at_ground, scale_height, rho_ground, rho_top),
        host_layout!(LimbDarkening: coefficients),
        host_layout!(ApproximateMultipleScattering: min_scattering, min_light_transmittance, gain, height_exponent, light_tint, pad0, pad1, pad2),
        host_layout!(Atmosphere: bottom_radius, top_radius, constituent_count, has_refraction, refraction, approximate_multiple_scattering, vertical_scattering_optical_depth, constituents),
        host_layout!(Body: centre, albedo, has_atmosphere, reflectance, pad1, pad2, atmosphere, airglow),
        host_layout!(Airglow: heights, zenith_radiance),
        host_layout!(Light: direction, irradiance, disc_radiance, position, limb_darkening),
        host_layout!(Camera: forward, right, up, width, height, star_radiance_scale, pad1),
        host_layout!(Star: direction, irradiance),
        host_layout!(ApparentDisc: centre, vertical, centre_radiance),
        host_layout!(SkyViewFrame: up, light_horizontal, light_side, horizon, discs),
        host_layout!(DepthProjection: near, far, reversed, aerial_perspective_distance),
        host_layout!(ToneMap: white_point, exposure, to_xyz, rod_colour, night_vision),
        host_layout!(
            EnvironmentParams: size,
            source_size,
            source_levels,
            samples,
            alpha,
            up_z,
            face,
            broad_alpha,
            broad_level,
            row,
            _pad1,
            _pad2
        ),
        host_layout!(
            SceneUniforms: camera,
            sky_view,
            depth,
            body_count,
            light_count,
            view_steps,
            sky_view_exact_from_column,
            sun_disc,
            exact_transmittance,
            ray_count,
            ground_sky_irradiance,
            sky_background,
            bodies,
            lights,
        ),
        host_layout!(Ray: origin, direction),
    ]
}
