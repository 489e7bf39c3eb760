//! What the page calls: a `Viewer` bound to a canvas, and the state functions of `state.rs`
//! with JSON in and out (wasm32 only).

use crate::display::{Display, RADIANCE_FORMAT};
use crate::state;
use serde_json::{Map, Value};
use skyscatter::Scene;
use skyscatter_gpu::SkyRenderer;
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
    scene: Option<Scene>,
    /// The bodies the renderer's tables were last built for (`record`); `None`: build them at
    /// the next frame.
    tables_for: Option<String>,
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
        // The shader writes sRGB-encoded values itself (the core's tone map ends in the sRGB
        // curve), and the canvas's preferred formats are the non-sRGB ones.
        config.format = config.format.remove_srgb_suffix();
        // The last frame stays readable after presentation, for the screenshot button.
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        surface.configure(&device, &config);
        let renderer = SkyRenderer::new(&device, &queue, RADIANCE_FORMAT);
        let display = Display::new(&device, config.format);
        Ok(Viewer {
            _instance: instance,
            surface,
            device,
            queue,
            config,
            renderer,
            display,
            scene: None,
            tables_for: None,
        })
    }

    /// Which renderer draws the picture (the benchmark reports it).
    pub fn renderer_name(&self) -> String {
        let path = self.renderer.path().map_or("none yet", |p| match p {
            skyscatter_gpu::Path::Lut => "LUT path",
            skyscatter_gpu::Path::RayMarch => "ray-march path",
        });
        format!("skyscatter-gpu SkyRenderer, {path}")
    }

    /// Show the scene of this state (JSON, see `state.rs`) at the canvas's size. A bad value is
    /// an error naming the control; the previous picture stays.
    pub fn set_state(&mut self, state_json: &str) -> Result<(), JsValue> {
        let scene = state::scene(&parse_state(state_json)?, self.config.width, self.config.height).map_err(js_error)?;
        self.show(scene)
    }

    fn show(&mut self, scene: Scene) -> Result<(), JsValue> {
        self.renderer.update(&scene).map_err(js_error)?;
        self.display.update(&self.device, &self.queue, &scene);
        self.scene = Some(scene);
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
                let _ = self.show(scene);
            }
        }
    }

    /// Draw one frame. Resolves to the milliseconds from its submission to the queue's
    /// `onSubmittedWorkDone`: the GPU's time for the frame, which requestAnimationFrame's vsync
    /// does not cap.
    pub fn frame(&mut self) -> Result<js_sys::Promise, JsValue> {
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                self.surface.configure(&self.device, &self.config);
                return Err(js_error(format!("no canvas texture this frame ({other:?}); reconfigured")));
            }
        };
        let view = texture.texture.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        if let (Some(radiance), Some(scene)) = (self.display.radiance_view(), &self.scene) {
            // The tables depend on the bodies' radii, albedos and atmospheres only (the sun's
            // direction and the camera are their coordinates, not their inputs): rebuilt when
            // those change, reused while the sun and the camera move.
            let key = tables_key(scene);
            if self.tables_for.as_ref() == Some(&key) {
                self.renderer.record_view(&mut encoder, radiance);
            } else {
                self.renderer.record(&mut encoder, radiance);
                self.tables_for = Some(key);
            }
        }
        self.display.record(&mut encoder, &view);
        let performance = web_sys::window().and_then(|w| w.performance()).ok_or_else(|| js_error("no performance"))?;
        let submitted = performance.now();
        self.queue.submit([encoder.finish()]);
        self.queue.present(texture);
        let queue = self.queue.clone();
        Ok(js_sys::Promise::new(&mut |resolve, _reject| {
            let performance = performance.clone();
            queue.on_submitted_work_done(move || {
                let _ = resolve.call1(&JsValue::NULL, &JsValue::from_f64(performance.now() - submitted));
            });
        }))
    }
}
