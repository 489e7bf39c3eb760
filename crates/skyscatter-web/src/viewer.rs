//! What the page calls: a `Viewer` bound to a canvas, and the state functions of `state.rs`
//! with JSON in and out (wasm32 only).

use crate::display::{Display, RADIANCE_FORMAT};
use crate::spectral::Spectral;
use crate::state;
use serde_json::{Map, Value};
use skyscatter::render::ToneMap;
use skyscatter::spectrum::SpectralSampling;
use skyscatter::Scene;
use skyscatter_gpu::SkyRenderer;
use std::sync::{Arc, Mutex};
use wasm_bindgen::prelude::*;

fn js_error(e: impl std::fmt::Display) -> JsValue {
    JsValue::from_str(&e.to_string())
}

fn parse_state(json: &str) -> Result<Map<String, Value>, JsValue> {
    serde_json::from_str(json).map_err(|e| js_error(format!("viewer state: {e}")))
}

/// The presets' names, as a JSON array, in `skyscatter presets` order.
#[wasm_bindgen]
pub fn preset_names() -> String {
    serde_json::to_string(&skyscatter::presets::names()).unwrap_or_default()
}

/// The control groups and every control of `preset` with the preset's values, as JSON.
#[wasm_bindgen]
pub fn controls(preset: &str) -> Result<String, JsValue> {
    let controls = state::controls(preset).map_err(js_error)?;
    let description = skyscatter::presets::scene(preset).map_err(js_error)?.description;
    let out = serde_json::json!({ "groups": state::GROUPS, "controls": controls, "description": description });
    Ok(out.to_string())
}

/// The `skyscatter render` command for the same scene.
#[wasm_bindgen]
pub fn command_line(state_json: &str, width: u32, height: u32) -> Result<String, JsValue> {
    state::command_line(&parse_state(state_json)?, width, height).map_err(js_error)
}

/// `[elevation, azimuth]` in degrees of the ray through canvas pixel `(x, y)`, or undefined.
#[wasm_bindgen]
pub fn elevation_azimuth_at(state_json: &str, width: u32, height: u32, x: f64, y: f64) -> Option<Vec<f64>> {
    let scene = state::scene(&parse_state(state_json).ok()?, width, height).ok()?;
    state::elevation_azimuth_at(&scene, x, y).map(|(e, a)| vec![e, a])
}

/// What the renderer's tables are built from: every body but its position, and the scene's
/// multiple-scattering mode.
fn tables_key(scene: &Scene) -> String {
    let bodies: Vec<_> = scene.bodies.iter().map(|b| (b.radius_m, b.albedo, &b.atmosphere)).collect();
    serde_json::to_string(&(bodies, scene.render.multiple_scattering, scene.wavelengths_nm)).unwrap_or_default()
}

/// The renderer behind one canvas.
#[wasm_bindgen]
pub struct Viewer {
    // Held for the surface's lifetime: the browser's WebGPU objects hang off it.
    _instance: wgpu::Instance,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: SkyRenderer,
    display: Display,
    spectral: Spectral,
    scene: Option<Scene>,
    /// The shown state's spectral sampling; `None`: the scene's own three channels.
    sampling: Option<SpectralSampling>,
    /// The bodies the renderer's tables were last built for (`record`); `None`: build them at
    /// the next frame.
    tables_for: Option<String>,
    /// The last frame was drawn by the renderer's render pass straight into the canvas
    /// (`record_display`), not through the radiance texture.
    drawn_in_display: bool,
    /// The lit sphere in the picture's corner, and what it is made of (`None`: not drawn).
    sphere: crate::sphere::LitSphere,
    sphere_material: Option<state::SphereMaterial>,
}

#[wasm_bindgen]
impl Viewer {
    /// Ask the browser for a WebGPU device and bind it to `canvas` (its current size in pixels).
    pub async fn create(canvas: web_sys::HtmlCanvasElement) -> Result<Viewer, JsValue> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::BROWSER_WEBGPU,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let (width, height) = (canvas.width().max(1), canvas.height().max(1));
        let surface = instance.create_surface(wgpu::SurfaceTarget::Canvas(canvas)).map_err(js_error)?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                compatible_surface: Some(&surface),
                ..Default::default()
            })
            .await
            .map_err(js_error)?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("skyscatter-web"),
                // The adapter's own limits: the renderer's tables and passes fit WebGPU's defaults,
                // and asking for no less than the adapter has never fails.
                required_limits: adapter.limits(),
                // The sky-view table in f32 where the device filters it
                // (`bindings::sky_view_lut_format`).
                required_features: adapter.features() & wgpu::Features::FLOAT32_FILTERABLE,
                ..Default::default()
            })
            .await
            .map_err(js_error)?;
        // Validation errors reach the console as errors, where the browser tests look for them.
        device.on_uncaptured_error(std::sync::Arc::new(|e| {
            web_sys::console::error_1(&JsValue::from_str(&format!("WebGPU: {e}")));
        }));
        let mut config = surface
            .get_default_config(&adapter, width, height)
            .ok_or_else(|| js_error("this canvas cannot show WebGPU output"))?;
        // The canvas's preferred formats are the non-sRGB ones, into which the march's display
        // pass and the lit sphere write sRGB-encoded values themselves (the core's tone map ends
        // in the sRGB curve); the LUT path's display pass draws through an sRGB view of the
        // same texture, which encodes as it stores (`SkyRenderer::add_display_format`).
        config.format = config.format.remove_srgb_suffix();
        config.view_formats = vec![config.format.add_srgb_suffix()];
        // The last frame stays readable after presentation, for the screenshot button.
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        surface.configure(&device, &config);
        let mut renderer = SkyRenderer::new(&device, &queue, RADIANCE_FORMAT);
        renderer.add_display_format(config.format.add_srgb_suffix());
        let display = Display::new(&device, config.format);
        let spectral = Spectral::new(&device);
        let sphere = crate::sphere::LitSphere::new(&device, config.format);
        Ok(Viewer {
            _instance: instance,
            surface,
            device,
            queue,
            config,
            renderer,
            display,
            spectral,
            scene: None,
            sampling: None,
            tables_for: None,
            drawn_in_display: false,
            sphere,
            sphere_material: None,
        })
    }

    /// Which renderer draws the picture (the benchmark reports it).
    pub fn renderer_name(&self) -> String {
        let path = self.renderer.path().map_or("none yet", |p| match p {
            skyscatter_gpu::Path::Lut => "LUT path",
            skyscatter_gpu::Path::RayMarch => "ray-march path",
        });
        let how = if self.drawn_in_display { ", drawn in the canvas's render pass" } else { "" };
        format!("skyscatter-gpu SkyRenderer, {path}{how}")
    }

    /// Whether the sun moves from frame to frame (Play, the benchmark's sun step): a frame whose
    /// sky differs from the last one's only by the sun takes its sky-view table from the
    /// renderer's stack over the sun's elevation, built at the first such frame
    /// (`SkyRenderer::set_sun_stack`); off, the table is marched again at the next frame.
    pub fn set_sun_moving(&mut self, on: bool) {
        self.renderer.set_sun_stack(on);
    }

    /// Show the scene of this state (JSON, see `state.rs`) at the canvas's size. A bad value is
    /// an error naming the control; the previous picture stays.
    pub fn set_state(&mut self, state_json: &str) -> Result<(), JsValue> {
        let state = parse_state(state_json)?;
        let scene = state::scene(&state, self.config.width, self.config.height).map_err(js_error)?;
        let sampling = state::spectral(&state).map_err(js_error)?;
        let sphere = state::sphere(&state).map_err(js_error)?;
        self.show(scene, sampling)?;
        self.sphere_material = sphere;
        Ok(())
    }

    fn show(&mut self, scene: Scene, sampling: Option<SpectralSampling>) -> Result<(), JsValue> {
        let size = (scene.camera.width, scene.camera.height);
        match &sampling {
            None => {
                self.renderer.update(&scene).map_err(js_error)?;
                let tone = ToneMap::of_scene(&scene);
                self.display.update(&self.device, &self.queue, &tone, size);
                self.spectral.clear();
            }
            Some(sampling) => {
                let batches = state::spectral_batches(&scene, sampling).map_err(js_error)?;
                // Every batch is checked here, so that a frame never fails half-way; `frame`
                // updates the renderer again before each batch.
                for b in &batches {
                    self.renderer.update(b).map_err(js_error)?;
                }
                let tone = ToneMap::photometric_of_scene(&scene, state::SPECTRAL_EV100);
                let srgb = self.display.update(&self.device, &self.queue, &tone, size);
                self.spectral.prepare(&self.device, sampling, batches, srgb, size);
                // The renderer now holds the last batch's uniforms, not the scene's.
                self.tables_for = None;
            }
        }
        self.scene = Some(scene);
        self.sampling = sampling;
        Ok(())
    }

    /// Follow a new canvas size in pixels; the scene's camera follows at the next `set_state`.
    pub fn resize(&mut self, width: u32, height: u32) {
        let (width, height) = (width.max(1), height.max(1));
        if (width, height) != (self.config.width, self.config.height) {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.device, &self.config);
            if let Some(mut scene) = self.scene.take() {
                scene.camera.width = width;
                scene.camera.height = height;
                // The same scene at another size cannot become invalid.
                let sampling = self.sampling.take();
                let _ = self.show(scene, sampling);
            }
        }
    }

    /// Draw one frame. Resolves to the GPU's milliseconds for it: the sum over the frame's
    /// submissions of the time from each one's start (its submission, or the previous one's
    /// completion if later) to its `onSubmittedWorkDone`, which requestAnimationFrame's vsync
    /// does not cap. A spectral frame is one submission per batch of three wavelengths.
    pub fn frame(&mut self) -> Result<js_sys::Promise, JsValue> {
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                self.surface.configure(&self.device, &self.config);
                return Err(js_error(format!("no canvas texture this frame ({other:?}); reconfigured")));
            }
        };
        let view = texture.texture.create_view(&Default::default());
        let srgb_format = self.config.format.add_srgb_suffix();
        let srgb_view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor { format: Some(srgb_format), ..Default::default() });
        let performance = web_sys::window().and_then(|w| w.performance()).ok_or_else(|| js_error("no performance"))?;
        let clock = FrameClock::new(performance, self.queue.clone());
        if let (Some(batches), Some(target)) = (self.spectral.scenes(), self.spectral.batch_target()) {
            // `SkyRenderer::update` writes the renderer's uniforms with `write_buffer`, which
            // takes effect at the next submission: each batch is therefore its own submission,
            // and each records every table, since the atmosphere's coefficients differ per batch.
            let last = batches.len() - 1;
            for (k, batch) in batches.iter().enumerate() {
                self.renderer.update(batch).map_err(js_error)?;
                let mut encoder = self.device.create_command_encoder(&Default::default());
                self.renderer.record(&mut encoder, target);
                self.spectral.record(&mut encoder, k);
                if k == last {
                    if let Some(picture) = self.display.radiance_view() {
                        self.renderer.record_picture_meter(&mut encoder, self.display.tone_map(), picture);
                    }
                    self.display.record(&self.device, &mut encoder, &view, self.renderer.rod_image_view());
                }
                clock.submit(encoder.finish());
            }
            self.tables_for = None;
            self.drawn_in_display = false;
        } else {
            let mut encoder = self.device.create_command_encoder(&Default::default());
            if let (Some(radiance), Some(scene)) = (self.display.radiance_view(), &self.scene) {
                // The tables depend on the bodies' radii, albedos and atmospheres only (the sun's
                // direction and the camera are their coordinates, not their inputs): rebuilt when
                // those change, reused while the sun and the camera move.
                let key = tables_key(scene);
                let tables = self.tables_for.as_ref() != Some(&key);
                // The LUT path draws straight into the canvas; the march (several bodies, a
                // camera in space) writes radiance for the display pass.
                let drawn = self.renderer.record_display(
                    &mut encoder,
                    &srgb_view,
                    srgb_format,
                    self.display.tone_map(),
                    tables,
                );
                self.drawn_in_display = drawn;
                if !drawn {
                    if tables {
                        self.renderer.record(&mut encoder, radiance);
                    } else {
                        self.renderer.record_view(&mut encoder, radiance);
                    }
                    // `record_display` meters the LUT path's picture itself.
                    self.renderer.record_picture_meter(&mut encoder, self.display.tone_map(), radiance);
                    self.display.record(&self.device, &mut encoder, &view, self.renderer.rod_image_view());
                }
                self.tables_for = Some(key);
                if let Some(material) = self.sphere_material {
                    let tone = self.display.tone_map();
                    self.sphere
                        .record(&self.device, &mut self.renderer, &mut encoder, &view, tone, scene, material)
                        .map_err(js_error)?;
                }
            } else {
                self.display.record(&self.device, &mut encoder, &view, self.renderer.rod_image_view());
            }
            clock.submit(encoder.finish());
        }
        self.queue.present(texture);
        Ok(clock.finish())
    }
}

/// The GPU time of a frame's submissions, each counted from when the GPU could start it.
struct FrameClock {
    performance: web_sys::Performance,
    queue: wgpu::Queue,
    // Shared with the completion callbacks, which wgpu asks to be `Send`.
    times: Arc<Mutex<ClockState>>,
}

#[derive(Default)]
struct ClockState {
    total_ms: f64,
    last_done: f64,
    pending: usize,
    /// Set by `finish`: called with the total once nothing is pending.
    resolve: Option<js_sys::Function>,
}

impl ClockState {
    fn resolve_if_done(&mut self) {
        if self.pending == 0 {
            if let Some(resolve) = self.resolve.take() {
                let _ = resolve.call1(&JsValue::NULL, &JsValue::from_f64(self.total_ms));
            }
        }
    }
}

fn lock(times: &Mutex<ClockState>) -> std::sync::MutexGuard<'_, ClockState> {
    // One thread only: a poisoned lock still holds consistent times.
    times.lock().unwrap_or_else(|e| e.into_inner())
}

impl FrameClock {
    fn new(performance: web_sys::Performance, queue: wgpu::Queue) -> Self {
        let times = ClockState { last_done: f64::NEG_INFINITY, ..Default::default() };
        Self { performance, queue, times: Arc::new(Mutex::new(times)) }
    }

    fn submit(&self, commands: wgpu::CommandBuffer) {
        let submitted = self.performance.now();
        self.queue.submit([commands]);
        lock(&self.times).pending += 1;
        let (performance, times) = (self.performance.clone(), self.times.clone());
        self.queue.on_submitted_work_done(move || {
            let now = performance.now();
            let mut t = lock(&times);
            // Submissions queue behind each other: one starts when the previous one is done.
            t.total_ms += now - submitted.max(t.last_done);
            t.last_done = now;
            t.pending -= 1;
            t.resolve_if_done();
        });
    }

    /// Resolves to the total once every submission is done.
    fn finish(self) -> js_sys::Promise {
        let times = self.times;
        js_sys::Promise::new(&mut |resolve, _reject| {
            let mut t = lock(&times);
            t.resolve = Some(resolve);
            t.resolve_if_done();
        })
    }
}
