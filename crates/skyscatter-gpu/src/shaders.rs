//! The WGSL sources and how they are put together.
//!
//! WGSL has no `#include`. Each file under `src/shaders/` is a module named like the Rust module
//! it mirrors (`phase.wgsl` / `phase.rs`); `MODULES` lists, for each, the modules it calls and
//! the resources it binds. A pass's shader is plain concatenation in a fixed order:
//!
//! 1. the generated constants (`constants::wgsl_constants`),
//! 2. `types.wgsl`,
//! 3. the generated bindings of every resource the pass's modules use, plus its outputs,
//! 4. the modules the entry module needs, transitively, in `MODULES` order,
//! 5. the entry module.
//!
//! WGSL lets a function call one declared later in the module, so the order only has to be
//! fixed, not topological; the concatenation is all the preprocessing there is.

use crate::bindings::Resource;
use crate::constants::wgsl_constants;

/// One WGSL file.
#[derive(Clone, Copy, Debug)]
pub struct Module {
    pub name: &'static str,
    pub source: &'static str,
    /// Modules whose functions this one calls.
    pub requires: &'static [&'static str],
    /// Resources its functions read.
    pub binds: &'static [Resource],
}

macro_rules! module {
    ($name:literal, [$($req:literal),*], [$($res:ident),*]) => {
        Module {
            name: $name,
            source: include_str!(concat!("shaders/", $name, ".wgsl")),
            requires: &[$($req),*],
            binds: &[$(Resource::$res),*],
        }
    };
}

/// Every module, libraries first and passes after, in concatenation order.
pub const MODULES: &[Module] = &[
    module!("types", [], []),
    module!("geometry", [], []),
    module!("phase", [], []),
    module!("density", [], []),
    module!("atmosphere", ["density", "phase"], [Scene]),
    module!("lut", ["geometry"], []),
    module!("transmittance", ["atmosphere", "geometry"], [Scene]),
    module!("solar_disc", [], []),
    module!("refraction", ["solar_disc"], [Scene, RefractionLut]),
    module!("transmittance_table", ["lut", "atmosphere"], [Scene, TransmittanceLut]),
    // Its source is `multiple_scattering_moments.wgsl` or `_taps.wgsl`, by the device (`assemble`).
    module!("multiple_scattering_moments", ["lut"], [MultipleScatteringLut, LinearSampler]),
    module!(
        "multiple_scattering_table",
        ["lut", "atmosphere", "multiple_scattering_moments"],
        [Scene, MultipleScatteringLut]
    ),
    module!("ground_irradiance_table", [], [GroundIrradiance]),
    module!("multiple_scattering", ["transmittance", "transmittance_table", "multiple_scattering_table"], [Scene]),
    module!("bodies", ["transmittance", "transmittance_table", "refraction", "solar_disc"], [Scene]),
    module!("reflectance", [], []),
    module!("airglow", ["transmittance"], [Scene]),
    module!(
        "scattering",
        ["bodies", "multiple_scattering", "ground_irradiance_table", "reflectance", "airglow"],
        [Scene]
    ),
    module!("camera", [], [Scene]),
    // `scattering` for the airless bodies a sky ray meets in space (their surface radiance).
    module!("sky_view", ["lut", "transmittance_table", "refraction", "scattering"], [Scene, SkyViewLut, LinearSampler]),
    module!("tone_map", [], []),
    module!("full_screen", [], []),
    module!("spherical_harmonics", [], []),
    module!("environment_map", ["geometry"], []),
    module!("exposure_meter", ["tone_map"], [ToneMapOut, RodDispatchOut]),
    module!("point_splats", [], [Scene, StarRadiance]),
    // Passes.
    module!("transmittance_lut", ["transmittance", "lut"], [Scene]),
    module!("scattering_orders", ["multiple_scattering"], [Scene, ScatteringOrders]),
    module!("sky_view_lut", ["scattering", "lut"], [Scene]),
    module!("sky_view_encode", ["lut"], [Scene, SkyViewRadiance]),
    module!("sky_view_stack", ["scattering", "lut"], [Scene]),
    module!("sky_view_from_stack", ["lut", "atmosphere"], [Scene, SkyViewStack]),
    module!("aerial_perspective_lut", ["scattering", "camera"], [Scene]),
    module!("render_sky_view", ["sky_view", "camera", "point_splats"], [Scene]),
    module!("render_march", ["scattering", "camera", "point_splats"], [Scene]),
    module!("radiance_rays", ["scattering"], [Scene, Rays]),
    module!("apply_aerial_perspective", ["camera"], [Scene, AerialInscattering, AerialTransmittance, ColorIn, DepthIn]),
    module!("environment_sky", ["sky_view", "environment_map"], [EnvironmentParams]),
    module!("environment_sky_march", ["scattering", "environment_map"], [Scene, EnvironmentParams]),
    module!("environment_downsample", [], [EnvironmentParams, EnvironmentIn]),
    module!(
        "environment_prefilter",
        ["environment_map"],
        [EnvironmentParams, EnvironmentIn, EnvironmentCube, CubeSampler]
    ),
    module!("environment_sh", ["environment_map", "spherical_harmonics"], [EnvironmentParams, EnvironmentIn]),
    module!("meter_sky_view", ["exposure_meter", "sky_view", "camera", "point_splats"], [Scene]),
    module!("meter_picture", ["exposure_meter"], [ColorIn]),
    module!("rod_blur", ["tone_map"], [ColorIn, RodImage, ToneMap]),
    // Render passes.
    module!(
        "display_sky_view",
        ["sky_view", "camera", "tone_map", "full_screen", "point_splats"],
        [Scene, ToneMap, RodImage]
    ),
    module!("draw_point_splats", ["camera"], [Scene, Stars]),
];

pub fn module(name: &str) -> &'static Module {
    MODULES.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("no WGSL module {name}"))
}

/// `name` and every module it needs, transitively, in `MODULES` order.
pub fn closure(name: &str) -> Vec<&'static Module> {
    let mut wanted = vec![name];
    let mut i = 0;
    while i < wanted.len() {
        for r in module(wanted[i]).requires {
            if !wanted.contains(r) {
                wanted.push(r);
            }
        }
        i += 1;
    }
    MODULES.iter().filter(|m| wanted.contains(&m.name)).collect()
}

/// The resources `name`'s closure reads, plus `outputs`, each once, in binding order.
pub fn resources(name: &str, outputs: &[Resource]) -> Vec<Resource> {
    let mut all: Vec<Resource> =
        closure(name).iter().flat_map(|m| m.binds.iter().copied()).chain(outputs.iter().copied()).collect();
    all.sort_by_key(|r| r.binding());
    all.dedup();
    all
}

/// The complete source of module `name` with its needs (see the module docs), binding
/// `outputs` besides what its modules read, for textures of `formats`.
pub fn assemble(name: &str, outputs: &[Resource], formats: crate::bindings::TexelFormats) -> String {
    let mut s = wgsl_constants();
    s.push_str(&crate::shape::SceneShape::wgsl_overrides());
    s.push_str("\n// ---- types.wgsl\n");
    s.push_str(module("types").source);
    s.push_str("\n// ---- bindings (generated from bindings.rs)\n");
    for r in resources(name, outputs) {
        s.push_str(&r.wgsl_binding(formats));
    }
    for m in closure(name).into_iter().filter(|m| m.name != "types") {
        // The table's parts read by the hardware where the device filters f32, else by hand.
        let (file, source) = match m.name {
            "multiple_scattering_moments" if !formats.filterable_lut => MULTIPLE_SCATTERING_MOMENTS_BY_TAPS,
            _ => (m.name, m.source),
        };
        s.push_str(&format!("\n// ---- {file}.wgsl\n"));
        s.push_str(source);
    }
    s
}

/// `multiple_scattering_moments` for a device whose Rgba32Float tables do not filter: (file
/// name, source).
const MULTIPLE_SCATTERING_MOMENTS_BY_TAPS: (&str, &str) =
    ("multiple_scattering_moments_taps", include_str!("shaders/multiple_scattering_moments_taps.wgsl"));

/// The files that stand in for a module of `MODULES` on some devices (`assemble`).
pub const MODULE_VARIANTS: &[&str] = &[MULTIPLE_SCATTERING_MOMENTS_BY_TAPS.0];

/// A compute pass: its module, entry point and the resources it writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    TransmittanceLut,
    /// L_1: the second order's light from the sun and the direct beam on the ground.
    FirstScatteringOrder,
    /// E_1: the sun's light scattered once onto the ground.
    FirstGroundOrder,
    /// E_n from order n, n even / odd.
    GroundOrderEven,
    GroundOrderOdd,
    /// Order n + 1 from order n and E_{n−1}, n even / odd.
    ScatteringOrderEven,
    ScatteringOrderOdd,
    /// The series' tail, Ψ_ms with its dipole and the ground's sky irradiance, after an even /
    /// odd number of orders.
    FinishScatteringOrdersEven,
    FinishScatteringOrdersOdd,
    SkyViewLut,
    /// The sky-view table into its filterable half floats, scaled by its peak.
    SkyViewEncode,
    /// The sky-view table over the sun's elevation, for frames where only the sun moves.
    SkyViewStack,
    /// The sky-view table from the stack, instead of `SkyViewLut`'s march.
    SkyViewFromStack,
    AerialPerspectiveLut,
    RenderSkyView,
    RenderMarch,
    RadianceRays,
    ApplyAerialPerspective,
    EnvironmentSky,
    EnvironmentSkyMarch,
    EnvironmentDownsample,
    EnvironmentPrefilter,
    EnvironmentSh,
    /// Automatic exposure of the LUT path's picture, from the sky-view table, into the caller's
    /// tone map; and of a picture already drawn.
    MeterSkyView,
    MeterPicture,
    /// The rod image's blur along rows, from the picture, and then along columns.
    RodBlurRows,
    RodBlurColumns,
}

impl Pass {
    /// The passes that build the atmosphere tables, each once.
    pub const TABLE_PASSES: [Pass; 9] = [
        Pass::TransmittanceLut,
        Pass::FirstScatteringOrder,
        Pass::FirstGroundOrder,
        Pass::GroundOrderEven,
        Pass::GroundOrderOdd,
        Pass::ScatteringOrderEven,
        Pass::ScatteringOrderOdd,
        Pass::FinishScatteringOrdersEven,
        Pass::FinishScatteringOrdersOdd,
    ];

    /// The tables of one atmosphere in the order `AtmosphereTables::build` computes them: the
    /// transmittance, the first order, orders 2 … `orders` (each its ground irradiance, then the
    /// next order), and the sum with its tail (`ScatteringOrders`).
    pub fn atmosphere_tables(orders: usize) -> Vec<Pass> {
        let mut passes = vec![Pass::TransmittanceLut, Pass::FirstScatteringOrder, Pass::FirstGroundOrder];
        for n in 2..=orders {
            passes.extend(if n % 2 == 0 {
                [Pass::GroundOrderEven, Pass::ScatteringOrderEven]
            } else {
                [Pass::GroundOrderOdd, Pass::ScatteringOrderOdd]
            });
        }
        passes.push(if orders % 2 == 0 { Pass::FinishScatteringOrdersEven } else { Pass::FinishScatteringOrdersOdd });
        passes
    }

    /// Whether the pass is one of the scattering orders' (`scattering_orders.wgsl`).
    pub fn is_scattering_order(self) -> bool {
        Self::TABLE_PASSES.contains(&self) && self != Pass::TransmittanceLut
    }

    /// The passes of `record_environment`.
    pub const ENVIRONMENT: [Pass; 5] = [
        Pass::EnvironmentSky,
        Pass::EnvironmentSkyMarch,
        Pass::EnvironmentDownsample,
        Pass::EnvironmentPrefilter,
        Pass::EnvironmentSh,
    ];

    pub const ALL: [Pass; 27] = [
        Pass::TransmittanceLut,
        Pass::FirstScatteringOrder,
        Pass::FirstGroundOrder,
        Pass::GroundOrderEven,
        Pass::GroundOrderOdd,
        Pass::ScatteringOrderEven,
        Pass::ScatteringOrderOdd,
        Pass::FinishScatteringOrdersEven,
        Pass::FinishScatteringOrdersOdd,
        Pass::SkyViewLut,
        Pass::SkyViewEncode,
        Pass::SkyViewStack,
        Pass::SkyViewFromStack,
        Pass::AerialPerspectiveLut,
        Pass::RenderSkyView,
        Pass::RenderMarch,
        Pass::RadianceRays,
        Pass::ApplyAerialPerspective,
        Pass::EnvironmentSky,
        Pass::EnvironmentSkyMarch,
        Pass::EnvironmentDownsample,
        Pass::EnvironmentPrefilter,
        Pass::EnvironmentSh,
        Pass::MeterSkyView,
        Pass::MeterPicture,
        Pass::RodBlurRows,
        Pass::RodBlurColumns,
    ];

    pub fn module(self) -> &'static str {
        match self {
            Pass::TransmittanceLut => "transmittance_lut",
            Pass::FirstScatteringOrder
            | Pass::FirstGroundOrder
            | Pass::GroundOrderEven
            | Pass::GroundOrderOdd
            | Pass::ScatteringOrderEven
            | Pass::ScatteringOrderOdd
            | Pass::FinishScatteringOrdersEven
            | Pass::FinishScatteringOrdersOdd => "scattering_orders",
            Pass::SkyViewLut => "sky_view_lut",
            Pass::SkyViewEncode => "sky_view_encode",
            Pass::SkyViewStack => "sky_view_stack",
            Pass::SkyViewFromStack => "sky_view_from_stack",
            Pass::AerialPerspectiveLut => "aerial_perspective_lut",
            Pass::RenderSkyView => "render_sky_view",
            Pass::RenderMarch => "render_march",
            Pass::RadianceRays => "radiance_rays",
            Pass::ApplyAerialPerspective => "apply_aerial_perspective",
            Pass::EnvironmentSky => "environment_sky",
            Pass::EnvironmentSkyMarch => "environment_sky_march",
            Pass::EnvironmentDownsample => "environment_downsample",
            Pass::EnvironmentPrefilter => "environment_prefilter",
            Pass::EnvironmentSh => "environment_sh",
            Pass::MeterSkyView => "meter_sky_view",
            Pass::MeterPicture => "meter_picture",
            Pass::RodBlurRows | Pass::RodBlurColumns => "rod_blur",
        }
    }

    pub fn entry_point(self) -> &'static str {
        match self {
            Pass::TransmittanceLut => "build_transmittance_lut",
            Pass::FirstScatteringOrder => "gather_first_order",
            Pass::FirstGroundOrder => "ground_first_order",
            Pass::GroundOrderEven => "ground_order_even",
            Pass::GroundOrderOdd => "ground_order_odd",
            Pass::ScatteringOrderEven => "gather_order_even",
            Pass::ScatteringOrderOdd => "gather_order_odd",
            Pass::FinishScatteringOrdersEven => "finish_even_orders",
            Pass::FinishScatteringOrdersOdd => "finish_odd_orders",
            Pass::SkyViewLut => "build_sky_view_lut",
            Pass::SkyViewEncode => "encode_sky_view_lut",
            Pass::SkyViewStack => "build_sky_view_stack",
            Pass::SkyViewFromStack => "sky_view_from_stack",
            Pass::AerialPerspectiveLut => "build_aerial_perspective_lut",
            Pass::RenderSkyView => "render_sky_view",
            Pass::RenderMarch => "render_march",
            Pass::RadianceRays => "radiance_rays",
            Pass::ApplyAerialPerspective => "apply_aerial_perspective",
            Pass::EnvironmentSky => "build_environment_sky",
            Pass::EnvironmentSkyMarch => "build_environment_sky_march",
            Pass::EnvironmentDownsample => "build_environment_downsample",
            Pass::EnvironmentPrefilter => "build_environment_prefilter",
            Pass::EnvironmentSh => "build_environment_sh",
            Pass::MeterSkyView => "meter_sky_view",
            Pass::MeterPicture => "meter_picture",
            Pass::RodBlurRows => "rod_blur_rows",
            Pass::RodBlurColumns => "rod_blur_columns",
        }
    }

    /// Whether the pass writes the sky-view table's radiance (by its march, or from the stack).
    pub fn builds_sky_view(self) -> bool {
        matches!(self, Pass::SkyViewLut | Pass::SkyViewFromStack)
    }

    /// Whether the pass writes the picture (the caller's target) rather than a table.
    pub fn draws_picture(self) -> bool {
        matches!(self, Pass::RenderSkyView | Pass::RenderMarch)
    }

    /// What the pass writes.
    pub fn outputs(self) -> &'static [Resource] {
        match self {
            Pass::TransmittanceLut => &[Resource::TransmittanceLutOut],
            // One module, so one set of bindings: only the last pass writes the tables.
            Pass::FirstScatteringOrder
            | Pass::FirstGroundOrder
            | Pass::GroundOrderEven
            | Pass::GroundOrderOdd
            | Pass::ScatteringOrderEven
            | Pass::ScatteringOrderOdd
            | Pass::FinishScatteringOrdersEven
            | Pass::FinishScatteringOrdersOdd => {
                &[Resource::MultipleScatteringLutOut, Resource::GroundIrradianceOut, Resource::ScatteringOrders]
            }
            Pass::SkyViewLut | Pass::SkyViewFromStack => &[Resource::SkyViewRadianceOut],
            Pass::SkyViewStack => &[Resource::SkyViewStackOut],
            Pass::SkyViewEncode => &[Resource::SkyViewLutOut],
            Pass::AerialPerspectiveLut => &[Resource::AerialInscatteringOut, Resource::AerialTransmittanceOut],
            Pass::RenderSkyView | Pass::RenderMarch => &[Resource::Output],
            Pass::RadianceRays => &[Resource::RadianceOut],
            Pass::ApplyAerialPerspective => &[Resource::ColorOut],
            Pass::EnvironmentSky => &[Resource::EnvironmentOut],
            Pass::EnvironmentSkyMarch => &[Resource::EnvironmentOut],
            Pass::EnvironmentDownsample => &[Resource::EnvironmentOut],
            Pass::EnvironmentPrefilter => &[Resource::EnvironmentOut],
            Pass::EnvironmentSh => &[Resource::ShOut],
            Pass::MeterSkyView | Pass::MeterPicture => &[Resource::ToneMapOut, Resource::RodDispatchOut],
            Pass::RodBlurRows | Pass::RodBlurColumns => &[Resource::RodImageOut],
        }
    }

    /// Every resource bound, in binding order.
    pub fn resources(self) -> Vec<Resource> {
        resources(self.module(), self.outputs())
    }

    pub fn source(self, formats: crate::bindings::TexelFormats) -> String {
        assemble(self.module(), self.outputs(), formats)
    }

    /// A short label for benchmarks and debuggers.
    pub fn label(self) -> &'static str {
        match self {
            Pass::TransmittanceLut => "transmittance LUT",
            Pass::FirstScatteringOrder => "scattering orders: first",
            Pass::FirstGroundOrder => "scattering orders: first on the ground",
            Pass::GroundOrderEven => "scattering orders: even order on the ground",
            Pass::GroundOrderOdd => "scattering orders: odd order on the ground",
            Pass::ScatteringOrderEven => "scattering orders: after an even one",
            Pass::ScatteringOrderOdd => "scattering orders: after an odd one",
            Pass::FinishScatteringOrdersEven => "scattering orders: sum, tail and tables (even count)",
            Pass::FinishScatteringOrdersOdd => "scattering orders: sum, tail and tables (odd count)",
            Pass::SkyViewLut => "sky-view LUT",
            Pass::SkyViewEncode => "sky-view LUT: half floats",
            Pass::SkyViewStack => "sky-view stack over the sun's elevation",
            Pass::SkyViewFromStack => "sky-view LUT from the stack",
            Pass::AerialPerspectiveLut => "aerial-perspective froxels",
            Pass::RenderSkyView => "render from sky view",
            Pass::RenderMarch => "render by ray march",
            Pass::RadianceRays => "radiance of rays",
            Pass::ApplyAerialPerspective => "apply aerial perspective",
            Pass::EnvironmentSky => "environment: sky from the sky-view LUT",
            Pass::EnvironmentSkyMarch => "environment: sky by ray march",
            Pass::EnvironmentDownsample => "environment: downsample",
            Pass::EnvironmentPrefilter => "environment: GGX prefilter",
            Pass::EnvironmentSh => "environment: spherical harmonics",
            Pass::MeterSkyView => "automatic exposure: sky view",
            Pass::MeterPicture => "automatic exposure: picture",
            Pass::RodBlurRows => "night vision: rods' blur along rows",
            Pass::RodBlurColumns => "night vision: rods' blur along columns",
        }
    }
}
