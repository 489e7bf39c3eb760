// Types shared by every pass. The host mirrors each struct with a `#[repr(C)]` Rust struct in
// `uniforms.rs`; a test compares every member's offset and size with naga's layout of this file.
//
// Conventions (as in the core, `units.rs` and `lut.rs`):
// - lengths in m, coefficients in m⁻¹, angles in rad, radiance per unit of the suns' irradiance
//   unit per steradian;
// - positions are in the scene frame translated so that the camera (or, for ray queries, the
//   scene origin) is at 0: the host subtracts in f64 before rounding to f32, which keeps
//   planet-sized coordinates out of the shader wherever the camera is;
// - r is the distance to a body's centre, mu = cos(view zenith), mu_s = cos(sun zenith),
//   nu = cos(angle between view and sun directions).

alias Length = f32;
alias Number = f32;
alias Angle = f32;
alias Spectrum = vec3<f32>;
alias Position = vec3<f32>;
alias Direction = vec3<f32>;

/// `density::DensityProfile`: `kind` is one of the PROFILE_* constants; `params` holds
/// (scale_height_m) for exponential, (bottom_m, peak_m, top_m) for a tent, (k) for the
/// writeup's normalised profiles.
struct DensityProfile {
    params: vec4<f32>,
    kind: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

/// `phase::PhaseFunction`: `kind` is one of the PHASE_* constants; `g` per channel (xyz).
struct PhaseFunction {
    g: vec4<f32>,
    kind: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

/// `atmosphere::Constituent`. `scattering` already includes the constituent's strength.
/// units: m⁻¹ (xyz of scattering and absorption).
struct Constituent {
    density: DensityProfile,
    scattering: vec4<f32>,
    absorption: vec4<f32>,
    phase: PhaseFunction,
    /// xyz: the phase function's mean cosine ḡ (`PhaseFunction::mean_cosine`).
    mean_cosine: vec4<f32>,
    /// xyz: the λ₂ with which it passes on a quadrupole (`PhaseFunction::quadrupole_transfer`).
    quadrupole_transfer: vec4<f32>,
    /// xyz: the share f of its scattering that stays in the sun's beam, its forward peak
    /// (`PhaseFunction::forward_peak`).
    forward_peak: vec4<f32>,
    /// xyz: the value its phase is clipped at to take the peak out
    /// (`PhaseFunction::forward_peak_clip`; f32's largest for none). units: sr⁻¹.
    forward_peak_clip: vec4<f32>,
}

/// `atmosphere::Refraction`, with the refractive radii ρ = n r of the ground and the top of
/// the shell that the refraction table is laid out on (`refraction::RefractionTable`).
/// units: 1, m, m, m.
struct Refraction {
    refractivity_at_ground: f32,
    scale_height: f32,
    rho_ground: f32,
    rho_top: f32,
}

/// `atmosphere::ApproximateMultipleScattering`.
struct ApproximateMultipleScattering {
    min_scattering: f32,
    min_light_transmittance: f32,
    gain: f32,
    height_exponent: f32,
    light_tint: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

/// `atmosphere::Atmosphere`. units: m (radii).
struct Atmosphere {
    bottom_radius: f32,
    top_radius: f32,
    constituent_count: u32,
    has_refraction: u32,
    refraction: Refraction,
    approximate_multiple_scattering: ApproximateMultipleScattering,
    /// τ_s of the whole shell per channel (xyz), `vertical_scattering_optical_depth`; w =
    /// `mean_scattering_height` (m), the depth of `ShadowSpread`.
    vertical_scattering_optical_depth: vec4<f32>,
    constituents: array<Constituent, MAX_CONSTITUENTS>,
}

/// `scene::Body`: `centre` xyz relative to the frame origin, w = radius. units: m.
struct Body {
    centre: vec4<f32>,
    albedo: vec4<f32>,
    has_atmosphere: u32,
    /// REFLECTANCE_LAMBERT or REFLECTANCE_LUNAR (`reflectance.wgsl`).
    reflectance: u32,
    pad1: u32,
    pad2: u32,
    atmosphere: Atmosphere,
    airglow: Airglow,
}

/// `airglow::Airglow`: heights.xyz the tent's bottom, peak and top above the ground, heights.w
/// its column (top − bottom)/2, 0 for a body without airglow (units: m); zenith_radiance.xyz
/// the layer's radiance at the zenith above the air (units: W m⁻² sr⁻¹ nm⁻¹).
struct Airglow {
    heights: vec4<f32>,
    zenith_radiance: vec4<f32>,
}

/// `solar_disc::LimbDarkening`: I(μ)/I(1) = Σ a_k μ^k, a_k per channel in xyz.
struct LimbDarkening {
    coefficients: array<vec4<f32>, 6>,
}

/// `scattering::LightSource`: `direction` xyz toward the sun, w = angular radius (rad);
/// `irradiance` xyz, w = cos(angular radius); `disc_radiance` xyz = E/Ω, w = 1 for a sun at a
/// finite `position` (xyz, frame-relative, m), 0 for a parallel beam; `position` w = the body
/// whose reflected light it is (`LightSource::emitter`), MAX_BODIES for a sun.
struct Light {
    direction: vec4<f32>,
    irradiance: vec4<f32>,
    disc_radiance: vec4<f32>,
    position: vec4<f32>,
    limb_darkening: LimbDarkening,
}

/// `render::CameraRig`: forward.w = field of view (rad); the model is the pipeline constant
/// `CAMERA_MODEL` (shape.rs).
struct Camera {
    /// w: the field of view (rad).
    forward: vec4<f32>,
    /// w: tan(fov/2), a perspective image plane's half width (set once per frame).
    right: vec4<f32>,
    up: vec4<f32>,
    width: u32,
    height: u32,
    /// The star radiance texture's value per unit of radiance, a power of two
    /// (`STAR_RADIANCE_PEAK_LOG2`; 1 without stars).
    star_radiance_scale: f32,
    pad1: u32,
}

/// The sky-view LUT's frame (`render::SkyView`): the camera's local zenith (w = r), the
/// reference light's horizontal direction and up × that (w: 1 for a full-azimuth table), and
/// each light's disc.
/// `ApparentDisc` (refraction.rs): a light's disc as the sky-view camera sees it. centre.xyz:
/// where its centre is seen, centre.w: sin α; vertical.xyz: toward the zenith, perpendicular
/// to the centre, vertical.w: the stretch 1 + δ′; centre_radiance.xyz: I(1), centre_radiance.w:
/// the squared chord from the centre beyond which no direction sees the disc.
struct ApparentDisc {
    centre: vec4<f32>,
    vertical: vec4<f32>,
    centre_radiance: vec4<f32>,
}

struct SkyViewFrame {
    up: vec4<f32>,
    light_horizontal: vec4<f32>,
    light_side: vec4<f32>,
    /// x: π − β, y: β (rad), the horizon's zenith angle and dip (`SkyViewHorizon`).
    horizon: vec4<f32>,
    discs: array<ApparentDisc, MAX_LIGHTS>,
}

/// How a depth value becomes a distance in `apply_aerial_perspective`: x = near plane (m),
/// y = far plane (m, may be +inf), z = 1 for reversed depth, w = the froxels' far distance (m).
struct DepthProjection {
    near: f32,
    far: f32,
    reversed: u32,
    aerial_perspective_distance: f32,
}

struct SceneUniforms {
    camera: Camera,
    sky_view: SkyViewFrame,
    depth: DepthProjection,
    body_count: u32,
    light_count: u32,
    view_steps: u32,
    /// Sky-view LUT columns from this one on are drawn by the pipeline with the exact light
    /// paths, those before it by the sunlit one (shape.rs, `Sunlight`).
    sky_view_exact_from_column: u32,
    sun_disc: u32,
    exact_transmittance: u32,
    ray_count: u32,
    /// 1: the ground is lit by the sky-irradiance table too (`lights_ground_with_sky`: in
    /// `approx` and `lut`; `none` is single scattering, the direct sun alone).
    ground_sky_irradiance: u32,
    /// xyz: the sky's uniform light beyond every atmosphere (`Context::sky_background`), seen
    /// through the transmittance where a ray leaves into space; zero without stars.
    /// units: W m⁻² sr⁻¹ nm⁻¹.
    sky_background: vec4<f32>,
    bodies: array<Body, MAX_BODIES>,
    lights: array<Light, MAX_LIGHTS>,
}

/// A star as the camera sees it (`stars::SeenStar`): direction.xyz where it is seen (scene
/// frame, unit, refraction included), irradiance.xyz per channel at the camera after the air
/// (units: the suns' irradiance unit, W m⁻² nm⁻¹). w unused.
struct Star {
    direction: vec4<f32>,
    irradiance: vec4<f32>,
}

/// One query of `radiance_rays`: origin (xyz, frame-relative, m) and unit direction (xyz).
struct Ray {
    origin: vec4<f32>,
    direction: vec4<f32>,
}

/// One step of `SkyRenderer::record_environment` (`uniforms::EnvironmentParams`).
struct EnvironmentParams {
    /// Face size in texels of the level written.
    size: u32,
    /// Face size of the source cube's level 0, and its number of levels.
    source_size: u32,
    source_levels: u32,
    /// GGX directions per texel.
    samples: u32,
    /// GGX α = r² of the level written (0: a copy of the source).
    alpha: f32,
    /// 1: cube coordinates (east, north, up); 0: (east, up, north).
    up_z: u32,
    /// The first face written (the dispatch's z adds to it).
    face: u32,
    /// α from which a level is the convolution summed over the source level `broad_level`.
    broad_alpha: f32,
    broad_level: u32,
    /// The first row written (prefilter steps write a band of rows).
    row: u32,
    _pad1: u32,
    _pad2: u32,
}
