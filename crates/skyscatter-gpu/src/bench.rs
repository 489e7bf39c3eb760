//! GPU benchmark: the time of each pass (GPU timestamps) and of a whole frame, every table
//! rebuilt, on the LUT path and on the ray-march path.

use crate::headless::{display_texture, output_texture, read_buffer, tone_map_buffer, Gpu, DISPLAY_FORMAT};
use crate::renderer::{Path, SkyRenderer};
use crate::shaders::Pass;
use skyscatter::scene::RenderPath;
use skyscatter::{presets, Error, Scene};

/// Timings of one path: per pass and whole frame, medians over the frames. units: ms.
#[derive(Clone, Debug)]
pub struct PathTimings {
    pub path: Path,
    pub passes: Vec<(Pass, f64)>,
    pub frame_ms: f64,
    /// Host wall clock around submitting one frame and waiting for the queue to be idle (median):
    /// an upper bound that includes submission overhead, and a check on drivers whose
    /// timestamps do not bracket the work (lavapipe's per-pass spans do not).
    pub host_frame_ms: f64,
    /// True when the times come from GPU timestamps; false: from the host clock around a
    /// blocking submit (an adapter without timestamp queries).
    pub gpu_timestamps: bool,
    /// Each pass alone: the host clock around its own blocking submission (median), whatever
    /// the driver's timestamps say. Empty unless asked for.
    pub host_passes: Vec<(Pass, f64)>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Submit `encoder` and wait for the queue to be idle: the host clock around both. units: ms.
fn blocking_submit_ms(gpu: &Gpu, encoder: wgpu::CommandEncoder) -> f64 {
    let start = std::time::Instant::now();
    gpu.queue.submit([encoder.finish()]);
    gpu.wait();
    start.elapsed().as_secs_f64() * 1e3
}

/// The benchmark scene: `earth` at 1920 × 1080, either path.
pub fn bench_scene(path: Path, width: u32, height: u32) -> Result<Scene, Error> {
    let mut scene = presets::scene("earth")?;
    scene.camera.width = width;
    scene.camera.height = height;
    scene.render.path = match path {
        Path::Lut => RenderPath::SkyView,
        Path::RayMarch => RenderPath::March,
    };
    Ok(scene)
}

/// Time `frames` whole frames (after one warm-up) of `scene`; with `per_pass_host_clock`, also
/// each pass in a submission of its own.
pub fn time_frames(
    gpu: &Gpu,
    renderer: &mut SkyRenderer,
    scene: &Scene,
    frames: usize,
    per_pass_host_clock: bool,
) -> Result<PathTimings, Error> {
    let path = renderer.update(scene)?;
    let (w, h) = renderer.size().expect("prepared");
    let texture = output_texture(&gpu.device, w, h);
    let view = texture.create_view(&Default::default());
    let passes = renderer.passes();
    let queries = 2 * passes.len() as u32;
    let mut per_pass: Vec<Vec<f64>> = vec![Vec::new(); passes.len()];
    let mut whole = Vec::new();
    let mut host = Vec::new();
    let query_set = gpu.timestamps.then(|| {
        gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: queries,
        })
    });
    let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("timestamps"),
        size: queries as u64 * 8,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let period_ns = gpu.queue.get_timestamp_period() as f64;
    for frame in 0..frames + 1 {
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps readback"),
            size: queries as u64 * 8,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        // Every frame measured whole, the atmosphere tables included (an untimed record would
        // reuse them: `SkyRenderer::record`).
        renderer.invalidate_tables();
        renderer.record_timed(&mut encoder, &view, query_set.as_ref().map(|q| (q, 0)));
        if let Some(q) = &query_set {
            encoder.resolve_query_set(q, 0..queries, &resolve, 0);
            encoder.copy_buffer_to_buffer(&resolve, 0, &readback, 0, queries as u64 * 8);
        }
        let host_ms = blocking_submit_ms(gpu, encoder);
        if frame == 0 {
            continue; // warm-up: pipeline caches, first-use allocations
        }
        host.push(host_ms);
        if query_set.is_some() {
            let bytes = read_buffer(gpu, &readback);
            let t: &[u64] = bytemuck::cast_slice(&bytes);
            let ms = |a: u64, b: u64| b.saturating_sub(a) as f64 * period_ns * 1e-6;
            for (k, v) in per_pass.iter_mut().enumerate() {
                v.push(ms(t[2 * k], t[2 * k + 1]));
            }
            whole.push(ms(t[0], t[queries as usize - 1]));
        } else {
            whole.push(host_ms);
        }
    }
    let mut host_passes = Vec::new();
    if per_pass_host_clock {
        for &pass in &passes {
            let mut times = Vec::new();
            for frame in 0..frames + 1 {
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                renderer.record_pass(&mut encoder, pass, &view);
                let ms = blocking_submit_ms(gpu, encoder);
                if frame > 0 {
                    times.push(ms);
                }
            }
            host_passes.push((pass, median(times)));
        }
    }
    let passes = passes.into_iter().zip(per_pass).map(|(p, v)| (p, median(v))).collect();
    Ok(PathTimings {
        host_passes,
        path,
        passes,
        frame_ms: median(whole),
        host_frame_ms: median(host),
        gpu_timestamps: query_set.is_some(),
    })
}

/// What a frame costs once the tables exist (the viewer's frames), host clock around a blocking
/// submit, medians. units: ms.
#[derive(Clone, Copy, Debug)]
pub struct ViewTimings {
    /// The per-pixel compute pass (`record_view`, nothing changed: no table rebuilt) into a
    /// storage texture of linear radiance.
    pub compute_ms: f64,
    /// The per-pixel render pass straight into an 8-bit display target, tone-mapped
    /// (`record_display`, no table rebuilt).
    pub display_ms: f64,
    /// The sun raised 0.1° before each frame: the sky-view table rebuilt (the tables of the
    /// bodies kept), then the render pass into the display target.
    pub sun_moving_display_ms: f64,
    /// The same with the sky-view stack (`SkyRenderer::set_sun_stack`): the first frame, which
    /// builds the stack, and the median of those after it, each reading its table from it.
    pub sun_moving_stack_first_ms: f64,
    pub sun_moving_stack_display_ms: f64,
}

/// The sun's step per frame of `ViewTimings::sun_moving_display_ms`. units: degrees.
pub const SUN_STEP_DEG: f64 = 0.1;

/// Time `frames` frames (after one warm-up) of each `ViewTimings` case for `scene` (on the LUT
/// path; its tables are built first).
pub fn time_view_frames(
    gpu: &Gpu,
    renderer: &mut SkyRenderer,
    scene: &Scene,
    frames: usize,
) -> Result<ViewTimings, Error> {
    renderer.add_display_format(DISPLAY_FORMAT);
    renderer.update(scene)?;
    let (w, h) = renderer.size().expect("prepared");
    let storage = output_texture(&gpu.device, w, h);
    let storage_view = storage.create_view(&Default::default());
    let display = display_texture(&gpu.device, w, h);
    let display_view = display.create_view(&Default::default());
    let tone = tone_map_buffer(&gpu.device, &skyscatter::render::ToneMap::of_scene(scene));
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    renderer.record(&mut encoder, &storage_view);
    blocking_submit_ms(gpu, encoder);
    let time = |renderer: &mut SkyRenderer, record: &mut dyn FnMut(&mut SkyRenderer, &mut wgpu::CommandEncoder)| {
        let mut times = Vec::new();
        for frame in 0..frames + 1 {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            record(renderer, &mut encoder);
            let ms = blocking_submit_ms(gpu, encoder);
            if frame > 0 {
                times.push(ms);
            }
        }
        median(times)
    };
    let compute_ms = time(renderer, &mut |r, e| r.record_view(e, &storage_view));
    let display_ms = time(renderer, &mut |r, e| {
        r.record_display(e, &display_view, DISPLAY_FORMAT, &tone, false);
    });
    let mut moving = scene.clone();
    let mut failed = None;
    let mut sun_step = |r: &mut SkyRenderer, e: &mut wgpu::CommandEncoder| {
        if let Some(s) = moving.suns.first_mut() {
            // Up by a step, back to the start before it would pass the zenith.
            let start = scene.suns[0].elevation_deg;
            s.elevation_deg =
                if s.elevation_deg + SUN_STEP_DEG < 89.0 { s.elevation_deg + SUN_STEP_DEG } else { start };
        }
        if let Err(err) = r.update(&moving) {
            failed = Some(err);
        }
        r.record_display(e, &display_view, DISPLAY_FORMAT, &tone, false);
    };
    let sun_moving_display_ms = time(renderer, &mut sun_step);
    renderer.set_sun_stack(true);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    sun_step(renderer, &mut encoder);
    let sun_moving_stack_first_ms = blocking_submit_ms(gpu, encoder);
    let sun_moving_stack_display_ms = time(renderer, &mut sun_step);
    renderer.set_sun_stack(false);
    if let Some(err) = failed {
        return Err(err);
    }
    Ok(ViewTimings {
        compute_ms,
        display_ms,
        sun_moving_display_ms,
        sun_moving_stack_first_ms,
        sun_moving_stack_display_ms,
    })
}

/// `record_environment` timed: a full update of a `size`² cube with its mip chain and the SH,
/// and each step alone (host clock around a blocking submit, medians). units: ms.
#[derive(Clone, Debug)]
pub struct EnvironmentTimings {
    pub size: u32,
    pub full_update_ms: f64,
    /// Each step of `EnvironmentStep::schedule`, alone.
    pub steps: Vec<(crate::renderer::EnvironmentStep, f64)>,
}

impl EnvironmentTimings {
    /// The costliest step: the most a one-step-per-frame time slice adds to a frame.
    pub fn largest_step_ms(&self) -> f64 {
        self.largest_step().map_or(0.0, |s| s.1)
    }

    pub fn largest_step(&self) -> Option<(crate::renderer::EnvironmentStep, f64)> {
        self.steps.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1))
    }
}

/// Time the environment of `scene` (its tables built first) at `size`² faces over `frames`
/// frames after one warm-up.
pub fn time_environment(
    gpu: &Gpu,
    renderer: &mut SkyRenderer,
    scene: &Scene,
    size: u32,
    frames: usize,
) -> Result<EnvironmentTimings, Error> {
    use crate::renderer::{EnvironmentStep, EnvironmentTarget};
    renderer.update(scene)?;
    let (w, h) = renderer.size().expect("prepared");
    let storage = output_texture(&gpu.device, w, h);
    let storage_view = storage.create_view(&Default::default());
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    renderer.record(&mut encoder, &storage_view);
    blocking_submit_ms(gpu, encoder);
    let mips = skyscatter::environment_map::mip_count(size as usize) as u32;
    let cube = crate::headless::environment_cube(&gpu.device, size, mips);
    let sh = crate::headless::environment_sh_buffer(&gpu.device);
    let target = EnvironmentTarget { cube: &cube, sh: &sh, up: skyscatter::environment_map::CubeUp::Y };
    let schedule = EnvironmentStep::schedule(&cube);
    let mut time = |steps: &[EnvironmentStep]| -> Result<f64, Error> {
        let mut times = Vec::new();
        for frame in 0..frames + 1 {
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            renderer.record_environment(&mut encoder, &target, steps)?;
            let ms = blocking_submit_ms(gpu, encoder);
            if frame > 0 {
                times.push(ms);
            }
        }
        Ok(median(times))
    };
    let full_update_ms = time(&schedule)?;
    let steps = schedule.iter().map(|&s| Ok((s, time(&[s])?))).collect::<Result<Vec<_>, Error>>()?;
    Ok(EnvironmentTimings { size, full_update_ms, steps })
}
