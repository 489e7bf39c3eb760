//! CPU-only checks of the WGSL: every file parses and validates with naga (each with the modules
//! it needs), and what host and shaders share agrees: binding indices, workgroup sizes and the
//! layout of every uniform struct.

use skyscatter_gpu::bindings::{Resource, TexelFormats};
use skyscatter_gpu::constants::*;
use skyscatter_gpu::shaders::{assemble, Pass, MODULES, MODULE_VARIANTS};
use skyscatter_gpu::uniforms::host_layouts;

/// Pictures and the sky-view table in f32 and the multiple-scattering table sampled by the
/// hardware (a device that filters f32), and the first two in half floats with the table read by
/// hand (one that does not: `bindings::sky_view_lut_format`, `TexelFormats::filterable_lut`).
const F32: TexelFormats = TexelFormats {
    output: wgpu::TextureFormat::Rgba32Float,
    sky_view_lut: wgpu::TextureFormat::Rgba32Float,
    filterable_lut: true,
};
const BOTH_FORMATS: [TexelFormats; 2] = [
    F32,
    TexelFormats {
        output: wgpu::TextureFormat::Rgba16Float,
        sky_view_lut: wgpu::TextureFormat::Rgba16Float,
        filterable_lut: false,
    },
];

fn parse_and_validate(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module =
        naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    (module, info)
}

#[test]
fn every_wgsl_file_parses_and_validates() {
    // Library modules with what they need; passes through their `Pass` (they bind outputs).
    let pass_modules: Vec<&str> = Pass::ALL.iter().map(|p| p.module()).collect();
    for m in MODULES.iter().filter(|m| !pass_modules.contains(&m.name)) {
        for format in BOTH_FORMATS {
            parse_and_validate(m.name, &assemble(m.name, &[], format));
        }
    }
    for pass in Pass::ALL {
        for format in BOTH_FORMATS {
            let (module, _) = parse_and_validate(pass.label(), &pass.source(format));
            assert!(
                module.entry_points.iter().any(|e| e.name == pass.entry_point()),
                "{}: no entry point {}",
                pass.label(),
                pass.entry_point()
            );
        }
    }
}

#[test]
fn every_shader_file_is_listed() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/shaders");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
        assert!(
            MODULES.iter().any(|m| m.name == stem) || MODULE_VARIANTS.contains(&stem.as_str()),
            "{} is not in shaders::MODULES",
            path.display()
        );
    }
}

#[test]
fn bindings_and_workgroup_sizes_match_the_host() {
    for pass in Pass::ALL {
        let (module, _) = parse_and_validate(pass.label(), &pass.source(F32));
        let bound: Vec<(String, u32, u32)> = module
            .global_variables
            .iter()
            .filter_map(|(_, g)| g.binding.as_ref().map(|b| (g.name.clone().unwrap_or_default(), b.group, b.binding)))
            .collect();
        let expected: Vec<Resource> = pass.resources();
        assert_eq!(bound.len(), expected.len(), "{}: {bound:?}", pass.label());
        for r in expected {
            assert!(
                bound.iter().any(|(n, g, b)| n == r.wgsl_name() && *g == 0 && *b == r.binding()),
                "{}: {:?} not at binding {}",
                pass.label(),
                r,
                r.binding()
            );
        }
        let entry = module.entry_points.iter().find(|e| e.name == pass.entry_point()).unwrap();
        let expected_size = match pass {
            Pass::FirstGroundOrder | Pass::GroundOrderEven | Pass::GroundOrderOdd => {
                [(GROUND_IRRADIANCE_MU_SAMPLES * GROUND_IRRADIANCE_PHI_SAMPLES) as u32, 1, 1]
            }
            Pass::FirstScatteringOrder => [(MS_SPHERE_MU_SAMPLES * MS_SPHERE_PHI_SAMPLES) as u32, 1, 1],
            Pass::ScatteringOrderEven | Pass::ScatteringOrderOdd => {
                [(HIGHER_ORDER_MU_SAMPLES * HIGHER_ORDER_PHI_SAMPLES) as u32, 1, 1]
            }
            Pass::FinishScatteringOrdersEven | Pass::FinishScatteringOrdersOdd => {
                [MULTIPLE_SCATTERING_LUT_WIDTH as u32, 1, 1]
            }
            Pass::RadianceRays
            | Pass::EnvironmentSh
            | Pass::SkyViewEncode
            | Pass::MeterSkyView
            | Pass::MeterPicture => [WORKGROUP_SIZE_1D, 1, 1],
            _ => [WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1],
        };
        assert_eq!(entry.workgroup_size, expected_size, "{}", pass.label());
    }
}

#[test]
fn generated_constants_equal_the_rust_values() {
    let source = assemble("types", &[], F32);
    let (module, _) = parse_and_validate("constants", &source);
    for (name, value) in shared_constants() {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name} missing"));
        let literal = match module.global_expressions[c.init] {
            naga::Expression::Literal(l) => l,
            ref e => panic!("{name}: {e:?}"),
        };
        match (value, literal) {
            (WgslValue::U32(x), naga::Literal::U32(y)) => assert_eq!(x, y, "{name}"),
            (WgslValue::F32(x), naga::Literal::F32(y)) => assert_eq!(x.to_bits(), y.to_bits(), "{name}"),
            (v, l) => panic!("{name}: {v:?} vs {l:?}"),
        }
    }
}

#[test]
fn uniform_layouts_match_naga() {
    // The structs of `types.wgsl`, and the tone map's of `tone_map.wgsl` (which the web
    // viewer's display passes include without the rest).
    let source = assemble("types", &[], F32) + skyscatter_gpu::shaders::module("tone_map").source;
    let (module, _) = parse_and_validate("types", &source);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (name, size, members) in host_layouts() {
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("WGSL struct {name} missing"));
        let naga::TypeInner::Struct { members: wgsl_members, span } = &ty.inner else {
            panic!("{name} is not a struct")
        };
        assert_eq!(*span as usize, size, "{name}: WGSL size {span}, Rust size {size}");
        assert_eq!(layouter[handle].size as usize, size, "{name}");
        let wgsl: Vec<(String, usize)> =
            wgsl_members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize)).collect();
        let rust: Vec<(String, usize)> = members.iter().map(|(n, o)| (n.to_string(), *o)).collect();
        assert_eq!(wgsl, rust, "{name}: member names and offsets (WGSL left, Rust right)");
    }
}

/// Every pass, in the general shape and in every specialisation `SceneShape` can produce,
/// translated by naga into what the other backends compile: SPIR-V (Vulkan), MSL (Metal) and
/// HLSL (DX12). wgpu runs these same naga back ends at pipeline creation, so a shader that
/// translates here reaches each platform's own compiler; that compiler itself (Metal's, DXC/FXC)
/// does not run on this machine. Bindings are faked (`fake_missing_bindings`), as the layout is
/// wgpu's to assign per backend.
#[test]
fn every_pass_translates_to_spirv_msl_and_hlsl_in_every_specialisation() {
    use naga::back::{hlsl, msl, spv};
    use skyscatter_gpu::shape::SceneShape;
    let mut shapes = vec![SceneShape::GENERAL];
    for several_bodies in [false, true] {
        for exact_light_paths in [false, true] {
            for multiple_scattering in [MULTIPLE_SCATTERING_NONE, MULTIPLE_SCATTERING_APPROX, MULTIPLE_SCATTERING_LUT] {
                for camera_model in [CAMERA_PERSPECTIVE, CAMERA_FISHEYE, CAMERA_EQUIRECT] {
                    // Both values of `several_lights` without doubling the shapes: it takes
                    // each across the bodies × light-paths pairs.
                    let several_lights = several_bodies ^ exact_light_paths;
                    // And both values of `stars` and of `airglow` for every camera model.
                    shapes.push(SceneShape {
                        several_bodies,
                        several_lights,
                        exact_light_paths,
                        multiple_scattering,
                        camera_model,
                        stars: !several_bodies,
                        airglow: !exact_light_paths,
                    });
                }
            }
        }
    }
    // (label, source, what the MSL and the HLSL must contain): the compute passes, and the
    // render passes of `record_display` and of the stars (vertex and fragment).
    let mut sources: Vec<(&str, String, &str, &str)> = Vec::new();
    for format in BOTH_FORMATS {
        for pass in Pass::ALL {
            sources.push((pass.label(), pass.source(format), "kernel void", "[numthreads("));
        }
        let display = skyscatter_gpu::renderer::DISPLAY_MODULE;
        sources.push((display, assemble(display, &[], format), "fragment ", "SV_Target"));
        let splats = skyscatter_gpu::renderer::POINT_SPLATS_MODULE;
        sources.push((splats, assemble(splats, &[], format), "vertex ", "SV_Position"));
    }
    let mut translated = 0;
    for (label, source, msl_entry, hlsl_entry) in &sources {
        let (module, info) = parse_and_validate(label, source);
        for shape in &shapes {
            let constants: naga::back::PipelineConstants =
                shape.constants().iter().map(|(name, value)| (name.to_string(), *value)).collect();
            let (module, info) = naga::back::pipeline_constants::process_overrides(&module, &info, None, &constants)
                .unwrap_or_else(|e| panic!("{label} {shape:?}: overrides: {e}"));
            spv::write_vec(&module, &info, &spv::Options::default(), None)
                .unwrap_or_else(|e| panic!("{label} {shape:?}: SPIR-V: {e}"));
            // MSL 2.0: macOS 10.13 / iOS 11, the oldest Metal that wgpu's Metal backend runs on.
            let msl_options = msl::Options { lang_version: (2, 0), ..Default::default() };
            let (msl_source, _) = msl::write_string(&module, &info, &msl_options, &msl::PipelineOptions::default())
                .unwrap_or_else(|e| panic!("{label} {shape:?}: MSL: {e}"));
            assert!(msl_source.contains(msl_entry), "{label}: no {msl_entry:?} entry in the MSL");
            // Shader model 5.1 is what FXC compiles, the strictest target of wgpu's DX12 backend.
            let hlsl_options = hlsl::Options { shader_model: hlsl::ShaderModel::V5_1, ..Default::default() };
            let mut hlsl_source = String::new();
            hlsl::Writer::new(&mut hlsl_source, &hlsl_options, &hlsl::PipelineOptions::default())
                .write(&module, &info, None)
                .unwrap_or_else(|e| panic!("{label} {shape:?}: HLSL: {e}"));
            assert!(hlsl_source.contains(hlsl_entry), "{label}: no {hlsl_entry:?} entry in the HLSL");
            translated += 1;
        }
    }
    eprintln!("translated {translated} pass specialisations to SPIR-V, MSL and HLSL");
}
