//! `skyscatter light`: the sun's and the sky's light at the camera, as an engine's directional
//! lights and sky light take them (schema in the README, "Lighting a scene").

use crate::cli::{load_scene, LightArgs};
use crate::render::apply_place;
use crate::CANCEL;
use serde_json::{json, Value};
use skyscatter::lighting::{cpu_panorama, cpu_spectral_panorama, panorama_scene, rec709_luminance, LightProbe};
use skyscatter::presets::DEFAULT_PRESET;
use skyscatter::scene::MultipleScatteringMode;
use skyscatter::spectrum::{spectral_scene, SpectralSampling};
use skyscatter::units::Spectrum;
use skyscatter::{Error, Scene};

/// Wavelengths of the photometric figures (lux, colours) of a run per scene channel: 12 over
/// 360–830 nm keep the illuminance of a daylight spectrum within 0.5 % of 471 (1 nm) on `earth`.
pub const PHOTOMETRY_WAVELENGTHS: usize = 12;

/// The panorama's width when not given: 256 × 128 puts the horizon on a row boundary and keeps
/// the quadrature well below the model's own error; the reference mode path traces every
/// direction, so it takes 64 × 32 (its noise averages out over the 2,048 directions).
fn panorama_width(a: &LightArgs, mode: MultipleScatteringMode) -> Result<u32, Error> {
    let w = a.resolution.unwrap_or(if mode == MultipleScatteringMode::Reference { 64 } else { 256 });
    if !(8..=4096).contains(&w) || w % 4 != 0 {
        return Err(Error::invalid(
            "--resolution",
            w,
            "8 to 4096 pixels, a multiple of 4 (an even height puts the horizon on a row boundary)",
        ));
    }
    Ok(w)
}

pub fn run(a: LightArgs) -> Result<(), Error> {
    let mut scene = load_scene(&a.scene, DEFAULT_PRESET)?;
    apply_place(&mut scene, &a.place)?;
    scene.validate()?;
    let width = panorama_width(&a, scene.render.multiple_scattering)?;
    let spectral = a.spectral.map(SpectralSampling::even).transpose()?;
    let mut gpu = a.gpu.then(GpuPanorama::new).transpose()?;
    let photometric = |sampling: &SpectralSampling, gpu: &mut Option<GpuPanorama>| match gpu {
        Some(g) => {
            LightProbe::photometric(&scene, sampling, width, &mut |contexts| g.spectral(&scene, contexts, sampling))
        }
        None => LightProbe::photometric(&scene, sampling, width, &mut |c| cpu_spectral_panorama(c, sampling, &CANCEL)),
    };
    let output = match &spectral {
        Some(sampling) => {
            let probe = photometric(sampling, &mut gpu)?;
            report(&scene, &probe, Some(&probe), width, sampling.wavelengths_nm.len(), gpu.as_ref())
        }
        None => {
            let probe = match &mut gpu {
                Some(g) => LightProbe::channels(&scene, width, &mut |ctx| g.channels(&ctx.scene))?,
                None => LightProbe::channels(&scene, width, &mut |ctx| cpu_panorama(ctx, &CANCEL))?,
            };
            // Lux and colours need a spectrum: from the scene's spectral models where it has them.
            let sampling = SpectralSampling::even(PHOTOMETRY_WAVELENGTHS)?;
            let photometry = match spectral_scene(&scene, [550.0; 3]) {
                Ok(_) => Some(photometric(&sampling, &mut gpu)?),
                Err(_) => None,
            };
            report(&scene, &probe, photometry.as_ref(), width, 0, gpu.as_ref())
        }
    };
    println!("{}", serde_json::to_string_pretty(&output).expect("json"));
    Ok(())
}

/// The JSON object. `probe` gives the per-channel values (in a spectral run, the photometric
/// probe itself); `photometry` the lux and colours, when the scene has spectra.
fn report(
    scene: &Scene,
    probe: &LightProbe,
    photometry: Option<&LightProbe>,
    width: u32,
    spectral_wavelengths: usize,
    gpu: Option<&GpuPanorama>,
) -> Value {
    let spectral = spectral_wavelengths > 0;
    let v3 = |s: Spectrum| json!([s.x, s.y, s.z]);
    let lux = |p: &LightProbe, i: usize| rec709_luminance(p.lights[i].irradiance);
    let lights: Vec<Value> = probe
        .lights
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let colour = match photometry {
                Some(p) if lux(p, i) > 0.0 => Some(p.lights[i].irradiance / lux(p, i)),
                Some(_) => None,
                // No spectrum: the channels taken as R, G, B, as the PNG shows them.
                None => (rec709_luminance(l.irradiance) > 0.0).then(|| l.irradiance / rec709_luminance(l.irradiance)),
            };
            json!({
                "name": l.name,
                "direction": v3(l.direction),
                "irradiance": v3(l.irradiance),
                "illuminance_lux": photometry.map(|p| lux(p, i)),
                "color_linear_srgb": colour.map(v3),
            })
        })
        .collect();
    let brightest = (0..probe.lights.len()).max_by(|&i, &j| {
        let key = |k: usize| photometry.map_or(probe.lights[k].irradiance.element_sum(), |p| lux(p, k));
        key(i).total_cmp(&key(j))
    });
    let sky_lux = photometry.map(|p| rec709_luminance(p.sky.irradiance_horizontal));
    // Each beam on a surface facing the frame's +z, plus the sky's light on it.
    let global = photometry.map(|p| {
        let beams: f64 = (0..p.lights.len()).map(|i| lux(p, i) * p.lights[i].direction.z.max(0.0)).sum();
        beams + sky_lux.unwrap_or(0.0)
    });
    let (frame, axes) = match scene.camera.position_m {
        None => ("enu", "the observer's east-north-up frame: x east, y north, z up"),
        Some(_) => ("scene", "the scene frame (the camera is placed in it, not on a body's surface)"),
    };
    let units = if spectral {
        json!({
            "kind": "photometric",
            "irradiance": "lx, linear Rec.709 (D65): each triple's Y (0.2126 R + 0.7152 G + 0.0722 B) is the illuminance",
            "radiance": "cd m^-2, linear Rec.709 (D65)",
        })
    } else {
        json!({
            "kind": "spectral channels",
            "wavelengths_nm": scene.wavelengths_nm,
            "irradiance": "W m^-2 nm^-1 per channel (the suns' irradiance units), normal to the beam",
            "radiance": "W m^-2 sr^-1 nm^-1 per channel",
        })
    };
    let e = &probe.sky.irradiance_horizontal;
    json!({
        "frame": frame,
        "frame_axes": axes,
        "position_m": v3(probe.position),
        "units": units,
        "mode": scene.render.multiple_scattering.to_string(),
        "path": probe.path,
        "gpu": gpu.map(|g| g.name.clone()),
        "panorama": [width, width / 2],
        "spectral_wavelengths": spectral_wavelengths,
        "photometry": match photometry {
            Some(_) if spectral => json!("this run's wavelengths"),
            Some(_) => json!(format!("{PHOTOMETRY_WAVELENGTHS} wavelengths over 360–830 nm from the scene's spectral models")),
            None => json!("none: the scene has no spectral models, so no lux; colours are the channels as R, G, B"),
        },
        "lights": lights,
        "sun": brightest.map(|i| lights[i].clone()),
        "sky": {
            "sh_basis": "real orthonormal, l <= 2, (l,m) = (0,0) (1,-1) (1,0) (1,1) (2,-2) (2,-1) (2,0) (2,1) (2,2); irradiance E(n) = sum A_l L_lm Y_lm(n) with A = pi, 2pi/3, pi/4",
            "sh": probe.sky.sh.coefficients.iter().map(|c| v3(*c)).collect::<Vec<_>>(),
            "irradiance_horizontal": [e.x, e.y, e.z],
            "illuminance_horizontal_lux": sky_lux,
        },
        "global_horizontal_illuminance_lux": global,
    })
}

/// The sky's panorama drawn by the GPU renderer.
struct GpuPanorama {
    gpu: skyscatter_gpu::Gpu,
    renderer: skyscatter_gpu::SkyRenderer,
    name: String,
}

impl GpuPanorama {
    fn new() -> Result<Self, Error> {
        let gpu = skyscatter_gpu::Gpu::new()?;
        let renderer = skyscatter_gpu::SkyRenderer::new(&gpu.device, &gpu.queue, skyscatter_gpu::bindings::LUT_FORMAT);
        let name = gpu.adapter_name();
        Ok(Self { gpu, renderer, name })
    }

    fn channels(&mut self, panorama: &Scene) -> Result<Vec<[f32; 3]>, Error> {
        Ok(skyscatter_gpu::headless::render_image(&self.gpu, &mut self.renderer, panorama)?.pixels)
    }

    /// `contexts` hold the panorama scene per batch; the GPU takes the scene and the sampling.
    fn spectral(
        &mut self,
        scene: &Scene,
        contexts: &[skyscatter::Context],
        sampling: &SpectralSampling,
    ) -> Result<Vec<[f32; 3]>, Error> {
        let panorama = panorama_scene(scene, contexts[0].scene.camera.width);
        Ok(skyscatter_gpu::headless::render_spectral(&self.gpu, &mut self.renderer, &panorama, sampling)?.pixels)
    }
}
