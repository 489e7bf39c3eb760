//! The constants host and shaders share, with one source of truth: the Rust values below (most
//! of them re-exported from the core) are written into a WGSL `const` block that every shader
//! begins with (`wgsl_constants`). No shader spells one of these numbers itself.

pub use skyscatter::bodies::{
    SHADOW_SPREAD_BIN_SHARES, SHADOW_SPREAD_DEPTH_SHARE, SHADOW_SPREAD_OFFSETS, SHADOW_SPREAD_SEGMENTS,
};
pub use skyscatter::geometry::SURFACE_TOLERANCE;
pub use skyscatter::lut::{
    GROUND_IRRADIANCE_SIZE, MULTIPLE_SCATTERING_LUT_HEIGHT, MULTIPLE_SCATTERING_LUT_WIDTH, SKY_VIEW_LUT_HEIGHT,
    SKY_VIEW_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT, TRANSMITTANCE_LUT_WIDTH,
};
pub use skyscatter::multiple_scattering::{
    DIFFUSIVITY_FACTOR, DIPOLE_RATIO_BOUND, GROUND_IRRADIANCE_MU_SAMPLES, GROUND_IRRADIANCE_PHI_SAMPLES,
    HIGHER_ORDER_MU_SAMPLES, HIGHER_ORDER_PHI_SAMPLES, LOG_TABLE_FLOOR, MAX_CONSTITUENTS, MAX_ORDER_RATIO,
    MS_MARCH_STEPS, MS_SPHERE_MU_SAMPLES, MS_SPHERE_PHI_SAMPLES, ORDER_MOMENTS, QUADRUPOLE_RATIO_BOUND,
};
pub use skyscatter::night_vision::{
    ACUITY_MIN_LUMINANCE_CD_M2, MAX_BLUR_PX, MESOPIC_A, MESOPIC_B, MIN_BLUR_PX, SCOTOPIC_AT_555, SCOTOPIC_LIMIT_CD_M2,
    SHALER_FIT,
};
pub use skyscatter::reflectance::{LUNAR_PHASE_G, LUNAR_SURGE_AMPLITUDE, LUNAR_SURGE_WIDTH};
pub use skyscatter::refraction::{
    DISC_CENTRE_MARGIN, GAUSS_LEGENDRE_6, GAUSS_LEGENDRE_8, LIMB_ROOT_STEPS, MIN_DISC_RADIUS,
    REFRACTION_LUT_APPARENT_ROW0, REFRACTION_LUT_HEIGHT, REFRACTION_LUT_HORIZON_ROW, REFRACTION_LUT_LIMB_ROW,
    REFRACTION_LUT_SUNLIGHT_ROWS, REFRACTION_LUT_WIDTH,
};
pub use skyscatter::render::{AUTO_EXPOSURE_KEY, METERING_GRID, REC709_LUMINANCE, SKY_VIEW_STEPS};
pub use skyscatter::solar_disc::{CHORD_INTEGRALS, GAUSS_LEGENDRE_16};
pub use skyscatter::transmittance::LIGHT_PATH_SEGMENTS;

/// The most bodies a GPU scene may have (each body's tables are one layer of the LUT arrays).
pub const MAX_BODIES: usize = 4;
/// The most lights a GPU scene may have: suns and lit bodies (a binary star and its planet's
/// Moon). Each costs a row of per-ray phase values in every march (`atmosphere.wgsl`).
pub const MAX_LIGHTS: usize = 3;

/// Workgroup side of the 2-D passes (8 × 8 = 64 invocations: two warps, one wavefront).
pub const WORKGROUP_SIZE_2D: u32 = 8;
/// Workgroup size of the 1-D passes (ray queries).
pub const WORKGROUP_SIZE_1D: u32 = 64;
/// Rows of a face per prefilter step of `record_environment`: a band bounds the largest step
/// (mip 1 of a 256² cube is 128 rows of 1,024 GGX reads a texel) to what a frame can spare.
pub const PREFILTER_BAND_ROWS: u32 = 32;

/// The sky-view stack (`sky_view_stack.wgsl`): the sky-view table of a one-sun sky over the
/// sun's elevation, from which each frame of a moving sun takes its table by interpolation
/// instead of a march. Its columns span the half azimuth as the table's own do (crowded toward
/// the sun), fewer of them: the phase values, which carry the sharp forward peak, are applied
/// per frame, and what the stack holds is smooth in the azimuth (by day, at a slice's own
/// elevation, within 0.002 % of the march; twilight's worst pixels near the horizon are the
/// columns' few percent: `tests/sky_view_stack.rs`).
pub const SKY_VIEW_STACK_WIDTH: u32 = 16;
/// The stack's slices over the sun's elevation e ∈ [−90°, 90°], at e = 90° sinh(k x)/sinh(k) for
/// x evenly over [−1, 1]: 0.28° apart at the horizon, where the sky changes fastest with the
/// sun, 0.9° at ±10°, 1.2° in deep twilight (−14°) and 7.6° at the zenith. With the slices read
/// quadratically in the logarithm (`sky_view_from_stack.wgsl`), 64 slices at k = 3.5 were off
/// by 1.2 % at −14°, these by 0.6 % (`tests/sky_view_stack.rs`).
pub const SKY_VIEW_STACK_SLICES: u32 = 96;
/// k of the slices' spacing.
pub const SKY_VIEW_STACK_CROWDING: f32 = 4.0;

/// Aerial-perspective froxels: N × N × N over the camera's image and depth (Hillaire 2020: 32³).
pub const AERIAL_PERSPECTIVE_SIZE: u32 = 32;
/// March steps inside each froxel slice.
pub const AERIAL_PERSPECTIVE_STEPS_PER_SLICE: u32 = 2;
/// Default far distance of the froxels. units: m. 128 km reaches past the horizon seen from a
/// mountain (113 km from 1 km up) while the quadratic slices keep the first one 125 m deep.
pub const AERIAL_PERSPECTIVE_DISTANCE_M: f32 = 128_000.0;

/// The star radiance texture's scale (`Camera::star_radiance_scale`, set per frame): the power
/// of two that brings the most any texel can hold, every seen star's irradiance over the
/// picture's smallest pixel (all of them on that pixel with their whole tent), to at most
/// 2^STAR_RADIANCE_PEAK_LOG2. In f32 (`bindings::star_radiance_format`) this is range to spare;
/// in half floats it is what keeps the stars. No texel can then overflow half floats (65504, about 2¹⁶, a
/// factor 2 above: room for the blend's roundings), and 29 binades of normal numbers lie below:
/// the seen stars sum to about 20 times the brightest (a December night over Paris), so the
/// brightest in the smallest pixel sits near 2¹⁰ and a V = 6.5 star (1/1,500 of Sirius), in a
/// pixel 60 times larger (the horizon row of a 90-row
/// panorama against its zenith row) and dimmed 300 times by the air, is still a normal number.
/// One fixed scale cannot do this for every camera: Sirius in a 4K pixel of a 1° field is
/// 7 W m⁻² sr⁻¹ nm⁻¹, a V = 6.5 star's corner share in a 64 × 32 panorama 10⁻¹³, 2⁴⁶ apart,
/// beyond the 2⁴⁰ half floats span with their subnormals.
pub const STAR_RADIANCE_PEAK_LOG2: i32 = 15;

/// `DensityProfile` variants.
pub const PROFILE_CONSTANT: u32 = 0;
pub const PROFILE_EXPONENTIAL: u32 = 1;
pub const PROFILE_TENT: u32 = 2;
pub const PROFILE_NORMALISED_EXPONENTIAL: u32 = 3;
pub const PROFILE_NORMALISED_MIE: u32 = 4;

/// `reflectance::Reflectance` as the shaders' `Body.reflectance`.
pub const REFLECTANCE_LAMBERT: u32 = 0;
pub const REFLECTANCE_LUNAR: u32 = 1;

/// `PhaseFunction` variants.
pub const PHASE_ISOTROPIC: u32 = 0;
pub const PHASE_RAYLEIGH: u32 = 1;
pub const PHASE_HENYEY_GREENSTEIN: u32 = 2;
pub const PHASE_CORNETTE_SHANKS: u32 = 3;

/// `MultipleScatteringMode` variants.
pub const MULTIPLE_SCATTERING_NONE: u32 = 0;
pub const MULTIPLE_SCATTERING_APPROX: u32 = 1;
pub const MULTIPLE_SCATTERING_LUT: u32 = 2;

/// `CameraModel` variants.
pub const CAMERA_PERSPECTIVE: u32 = 0;
pub const CAMERA_FISHEYE: u32 = 1;
pub const CAMERA_EQUIRECT: u32 = 2;

/// A constant's WGSL value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WgslValue {
    U32(u32),
    F32(f32),
}

fn u(x: usize) -> WgslValue {
    WgslValue::U32(u32::try_from(x).expect("shared constant fits in u32"))
}

/// Every shared constant, by its name in both languages.
pub fn shared_constants() -> Vec<(&'static str, WgslValue)> {
    use WgslValue::{F32, U32};
    vec![
        ("TRANSMITTANCE_LUT_WIDTH", u(TRANSMITTANCE_LUT_WIDTH)),
        ("TRANSMITTANCE_LUT_HEIGHT", u(TRANSMITTANCE_LUT_HEIGHT)),
        ("MULTIPLE_SCATTERING_LUT_WIDTH", u(MULTIPLE_SCATTERING_LUT_WIDTH)),
        ("MULTIPLE_SCATTERING_LUT_HEIGHT", u(MULTIPLE_SCATTERING_LUT_HEIGHT)),
        ("SKY_VIEW_LUT_WIDTH", u(SKY_VIEW_LUT_WIDTH)),
        ("SKY_VIEW_LUT_HEIGHT", u(SKY_VIEW_LUT_HEIGHT)),
        ("GROUND_IRRADIANCE_SIZE", u(GROUND_IRRADIANCE_SIZE)),
        ("GROUND_IRRADIANCE_MU_SAMPLES", u(GROUND_IRRADIANCE_MU_SAMPLES)),
        ("GROUND_IRRADIANCE_PHI_SAMPLES", u(GROUND_IRRADIANCE_PHI_SAMPLES)),
        ("MS_SPHERE_MU_SAMPLES", u(MS_SPHERE_MU_SAMPLES)),
        ("MS_SPHERE_PHI_SAMPLES", u(MS_SPHERE_PHI_SAMPLES)),
        ("HIGHER_ORDER_MU_SAMPLES", u(HIGHER_ORDER_MU_SAMPLES)),
        ("HIGHER_ORDER_PHI_SAMPLES", u(HIGHER_ORDER_PHI_SAMPLES)),
        ("MS_MARCH_STEPS", u(MS_MARCH_STEPS)),
        ("MAX_ORDER_RATIO", F32(MAX_ORDER_RATIO as f32)),
        ("ORDER_MOMENTS", u(ORDER_MOMENTS)),
        ("DIPOLE_RATIO_BOUND", F32(DIPOLE_RATIO_BOUND as f32)),
        ("QUADRUPOLE_RATIO_BOUND", F32(QUADRUPOLE_RATIO_BOUND as f32)),
        ("LIGHT_PATH_SEGMENTS", u(LIGHT_PATH_SEGMENTS)),
        ("SHADOW_SPREAD_SEGMENTS", u(SHADOW_SPREAD_SEGMENTS)),
        ("SHADOW_SPREAD_DEPTH_SHARE", F32(SHADOW_SPREAD_DEPTH_SHARE as f32)),
        ("SKY_VIEW_STEPS", u(SKY_VIEW_STEPS)),
        ("METERING_GRID_X", U32(METERING_GRID.0)),
        ("METERING_GRID_Y", U32(METERING_GRID.1)),
        ("AUTO_EXPOSURE_KEY", F32(AUTO_EXPOSURE_KEY as f32)),
        ("MESOPIC_A", F32(MESOPIC_A as f32)),
        ("MESOPIC_B", F32(MESOPIC_B as f32)),
        ("SCOTOPIC_AT_555", F32(SCOTOPIC_AT_555 as f32)),
        ("SCOTOPIC_LIMIT_CD_M2", F32(SCOTOPIC_LIMIT_CD_M2 as f32)),
        ("MIN_BLUR_PX", F32(MIN_BLUR_PX as f32)),
        ("ACUITY_MIN_LUMINANCE_CD_M2", F32(ACUITY_MIN_LUMINANCE_CD_M2 as f32)),
        ("MAX_BLUR_PX", F32(MAX_BLUR_PX as f32)),
        ("MAX_CONSTITUENTS", u(MAX_CONSTITUENTS)),
        ("MAX_BODIES", u(MAX_BODIES)),
        ("MAX_LIGHTS", u(MAX_LIGHTS)),
        ("WORKGROUP_SIZE_2D", U32(WORKGROUP_SIZE_2D)),
        ("WORKGROUP_SIZE_1D", U32(WORKGROUP_SIZE_1D)),
        ("PREFILTER_BAND_ROWS", U32(PREFILTER_BAND_ROWS)),
        ("AERIAL_PERSPECTIVE_SIZE", U32(AERIAL_PERSPECTIVE_SIZE)),
        ("SKY_VIEW_STACK_WIDTH", U32(SKY_VIEW_STACK_WIDTH)),
        ("SKY_VIEW_STACK_SLICES", U32(SKY_VIEW_STACK_SLICES)),
        ("SKY_VIEW_STACK_CROWDING", F32(SKY_VIEW_STACK_CROWDING)),
        ("AERIAL_PERSPECTIVE_STEPS_PER_SLICE", U32(AERIAL_PERSPECTIVE_STEPS_PER_SLICE)),
        ("REFRACTION_LUT_WIDTH", u(REFRACTION_LUT_WIDTH)),
        ("REFRACTION_LUT_HEIGHT", u(REFRACTION_LUT_HEIGHT)),
        ("REFRACTION_LUT_SUNLIGHT_ROWS", u(REFRACTION_LUT_SUNLIGHT_ROWS)),
        ("REFRACTION_LUT_APPARENT_ROW0", u(REFRACTION_LUT_APPARENT_ROW0)),
        ("REFRACTION_LUT_LIMB_ROW", u(REFRACTION_LUT_LIMB_ROW)),
        ("REFRACTION_LUT_HORIZON_ROW", u(REFRACTION_LUT_HORIZON_ROW)),
        ("LIMB_ROOT_STEPS", u(LIMB_ROOT_STEPS)),
        ("MIN_DISC_RADIUS", F32(MIN_DISC_RADIUS as f32)),
        ("DISC_CENTRE_MARGIN", F32(DISC_CENTRE_MARGIN as f32)),
        ("SURFACE_TOLERANCE", F32(SURFACE_TOLERANCE as f32)),
        ("DIFFUSIVITY_FACTOR", F32(DIFFUSIVITY_FACTOR as f32)),
        ("LOG_TABLE_FLOOR", F32(LOG_TABLE_FLOOR as f32)),
        ("PI", F32(std::f32::consts::PI)),
        ("PROFILE_CONSTANT", U32(PROFILE_CONSTANT)),
        ("PROFILE_EXPONENTIAL", U32(PROFILE_EXPONENTIAL)),
        ("PROFILE_TENT", U32(PROFILE_TENT)),
        ("PROFILE_NORMALISED_EXPONENTIAL", U32(PROFILE_NORMALISED_EXPONENTIAL)),
        ("PROFILE_NORMALISED_MIE", U32(PROFILE_NORMALISED_MIE)),
        ("REFLECTANCE_LAMBERT", U32(REFLECTANCE_LAMBERT)),
        ("REFLECTANCE_LUNAR", U32(REFLECTANCE_LUNAR)),
        ("LUNAR_PHASE_G", F32(LUNAR_PHASE_G as f32)),
        ("LUNAR_SURGE_AMPLITUDE", F32(LUNAR_SURGE_AMPLITUDE as f32)),
        ("LUNAR_SURGE_WIDTH", F32(LUNAR_SURGE_WIDTH as f32)),
        ("PHASE_ISOTROPIC", U32(PHASE_ISOTROPIC)),
        ("PHASE_RAYLEIGH", U32(PHASE_RAYLEIGH)),
        ("PHASE_HENYEY_GREENSTEIN", U32(PHASE_HENYEY_GREENSTEIN)),
        ("PHASE_CORNETTE_SHANKS", U32(PHASE_CORNETTE_SHANKS)),
        ("MULTIPLE_SCATTERING_NONE", U32(MULTIPLE_SCATTERING_NONE)),
        ("MULTIPLE_SCATTERING_APPROX", U32(MULTIPLE_SCATTERING_APPROX)),
        ("MULTIPLE_SCATTERING_LUT", U32(MULTIPLE_SCATTERING_LUT)),
        ("CAMERA_PERSPECTIVE", U32(CAMERA_PERSPECTIVE)),
        ("CAMERA_FISHEYE", U32(CAMERA_FISHEYE)),
        ("CAMERA_EQUIRECT", U32(CAMERA_EQUIRECT)),
    ]
}

/// The WGSL `const` block of `shared_constants`, generated at pipeline creation.
pub fn wgsl_constants() -> String {
    let mut s = String::from("// Generated from the Rust constants (skyscatter-gpu constants.rs): do not edit.\n");
    for (name, value) in shared_constants() {
        match value {
            WgslValue::U32(x) => s.push_str(&format!("const {name}: u32 = {x}u;\n")),
            // `{:?}` prints the shortest decimal that rounds back to the same f32.
            WgslValue::F32(x) => s.push_str(&format!("const {name}: f32 = {x:?};\n")),
        }
    }
    for (name, rows) in shared_arrays() {
        let first = rows.first().map_or(0, |r| r.len());
        let ty = if first == 1 { "f32".to_string() } else { format!("vec{first}<f32>") };
        let items: Vec<String> = rows
            .iter()
            .map(|r| {
                let v: Vec<String> = r.iter().map(|x| format!("{:?}", *x as f32)).collect();
                if first == 1 {
                    v[0].clone()
                } else {
                    format!("{ty}({})", v.join(", "))
                }
            })
            .collect();
        s.push_str(&format!("const {name} = array<{ty}, {}>({});\n", rows.len(), items.join(", ")));
    }
    s
}

/// The quadrature tables and coefficients host and shaders share, by their WGSL names: each row
/// is one array element (a scalar, or the components of a vector).
pub fn shared_arrays() -> Vec<(&'static str, Vec<Vec<f64>>)> {
    let pairs = |t: &[(f64, f64)]| t.iter().map(|&(x, w)| vec![x, w]).collect::<Vec<_>>();
    vec![
        ("GAUSS_LEGENDRE_6", pairs(&GAUSS_LEGENDRE_6)),
        ("GAUSS_LEGENDRE_8", pairs(&GAUSS_LEGENDRE_8)),
        ("GAUSS_LEGENDRE_16", pairs(&GAUSS_LEGENDRE_16)),
        ("CHORD_INTEGRALS", CHORD_INTEGRALS.iter().map(|&b| vec![b]).collect()),
        ("REC709_LUMINANCE", REC709_LUMINANCE.iter().map(|&w| vec![w]).collect()),
        ("SHALER_FIT", SHALER_FIT.iter().map(|&c| vec![c]).collect()),
        // (offset in ℓ, bin share) of each node of `bodies::ShadowSpread`.
        (
            "SHADOW_SPREAD_NODES",
            SHADOW_SPREAD_OFFSETS.iter().zip(&SHADOW_SPREAD_BIN_SHARES).map(|(&x, &w)| vec![x, w]).collect(),
        ),
    ]
}
