//! `skyscatter bench`: ray-marcher throughput on 1 and 2 threads, and LUT build times.

use crate::cli::BenchArgs;
use skyscatter::lut::{MULTIPLE_SCATTERING_LUT_HEIGHT, MULTIPLE_SCATTERING_LUT_WIDTH};
use skyscatter::multiple_scattering::{build_transmittance_lut, scattering_orders, AtmosphereTables, ScatteringOrders};
use skyscatter::render::{CameraRig, Renderer};
use skyscatter::scene::{CameraModel, RenderPath};
use skyscatter::{presets, Context, Error};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let v = f();
    (v, t.elapsed().as_secs_f64())
}

/// Rays per second of the brute-force march over a sky (`earth`, fisheye of `rays` pixels).
fn march_rays_per_second(ctx: &Context, rays: u32, threads: usize) -> Result<f64, Error> {
    let mut rig = CameraRig::from_scene(&ctx.scene);
    rig.model = CameraModel::Fisheye;
    rig.fov = std::f64::consts::PI;
    let side = (rays as f64).sqrt().ceil() as u32;
    (rig.width, rig.height) = (side, side);
    let renderer = Renderer::new(ctx, rig)?;
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::Output(e.to_string()))?;
    let cancel = AtomicBool::new(false);
    let (r, seconds) = time(|| pool.install(|| renderer.render_rows(0, side, &cancel)));
    r?;
    // Only the fisheye's inscribed circle casts rays.
    let cast = (side as f64 * side as f64) * std::f64::consts::PI / 4.0;
    Ok(cast / seconds)
}

pub fn run(a: BenchArgs) -> Result<(), Error> {
    if a.gpu {
        return run_gpu(&a);
    }
    let mut scene = presets::scene("earth")?;
    scene.render.path = RenderPath::March;
    let ctx = Context::new(scene.clone())?;
    let atmosphere = ctx.scene.bodies[0].atmosphere.clone().expect("earth has air");
    let albedo = ctx.scene.bodies[0].albedo;
    let (transmittance, t_transmittance) = time(|| build_transmittance_lut(&atmosphere));
    let tables = ctx.tables[0].clone().expect("tables");
    let (_, t_orders) = time(|| ScatteringOrders::build(&atmosphere, albedo, &tables));
    let (_, t_all) = time(|| AtmosphereTables::build(&atmosphere, albedo));
    drop(transmittance);
    let one = march_rays_per_second(&ctx, a.rays, 1)?;
    let two = march_rays_per_second(&ctx, a.rays, 2)?;
    let mut sky = scene.clone();
    sky.render.path = RenderPath::SkyView;
    sky.camera.model = CameraModel::Equirect;
    sky.camera.width = 2048;
    sky.camera.height = 1024;
    let sky_ctx = Context::new(sky)?;
    let rig = CameraRig::from_scene(&sky_ctx.scene);
    let (renderer, t_sky_view) = time(|| Renderer::new(&sky_ctx, rig));
    let renderer = renderer?;
    let cancel = AtomicBool::new(false);
    let (rows, t_equirect) = time(|| renderer.render_rows(0, 1024, &cancel));
    rows?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({
                "march_rays_per_second_1_thread": one,
                "march_rays_per_second_2_threads": two,
                "transmittance_lut_ms": t_transmittance * 1e3,
                "scattering_orders_ms": t_orders * 1e3,
                "all_atmosphere_tables_ms": t_all * 1e3,
                "sky_view_lut_ms": t_sky_view * 1e3,
                "equirect_2048x1024_from_sky_view_ms": t_equirect * 1e3,
            })
        );
    } else {
        println!("skyscatter bench (earth preset, CPU, double precision)");
        println!("  ray march, 1 thread      {:>12.0} rays/s", one);
        println!("  ray march, 2 threads     {:>12.0} rays/s  ({:.2}× one thread)", two, two / one);
        println!("  transmittance LUT        {:>9.1} ms  (256×64)", t_transmittance * 1e3);
        let orders = scattering_orders(&atmosphere);
        println!(
            "  scattering orders        {:>9.1} ms  ({orders} orders over {MULTIPLE_SCATTERING_LUT_WIDTH}×{MULTIPLE_SCATTERING_LUT_HEIGHT} and the ground)",
            t_orders * 1e3
        );
        println!("  all atmosphere tables    {:>9.1} ms  (transmittance and the orders)", t_all * 1e3);
        println!("  sky-view LUT             {:>9.1} ms  (192×108, 32 steps)", t_sky_view * 1e3);
        println!("  2048×1024 equirect       {:>9.1} ms  (from the sky-view LUT)", t_equirect * 1e3);
    }
    Ok(())
}

/// `bench --gpu`: per-pass GPU timestamps and whole 1920×1080 frames (every table rebuilt each
/// frame) on both paths of the GPU renderer, on the `earth` preset (the march timed smaller and
/// scaled); then the LUT path's frames with its tables kept: the compute and the render
/// variant of the per-pixel pass, and the frame of a moving sun.
fn run_gpu(a: &BenchArgs) -> Result<(), Error> {
    use skyscatter_gpu::bench::{
        bench_scene, time_environment, time_frames, time_view_frames, PathTimings, SUN_STEP_DEG,
    };
    use skyscatter_gpu::Path;
    let (width, height) = (a.width, a.height);
    let gpu = skyscatter_gpu::Gpu::new()?;
    let mut renderer = skyscatter_gpu::SkyRenderer::new(&gpu.device, &gpu.queue, skyscatter_gpu::bindings::LUT_FORMAT);
    let lut_frames = a.frames.max(1);
    let march_frames = (a.frames / 10).max(1);
    let lut_scene = bench_scene(Path::Lut, width, height)?;
    let lut = time_frames(&gpu, &mut renderer, &lut_scene, lut_frames, true)?;
    let view = time_view_frames(&gpu, &mut renderer, &lut_scene, lut_frames)?;
    // The environment (record_environment) at 256² faces, the envmap default, against the sky
    // frame with its tables kept (the render pass): what lighting costs per sky update.
    let env_frames = (a.frames / 10).max(1);
    let env = time_environment(&gpu, &mut renderer, &lut_scene, 256, env_frames)?;
    // The march is per pixel: timed on a quarter of each side (a sixteenth of the pixels, at
    // least 1×1) and scaled by the pixel count, so that a software rasteriser's minute-long frame
    // does not dominate the run. Its tables do not grow with the picture, so the scaled figure
    // is an upper bound.
    let (march_width, march_height) = (width.div_ceil(4), height.div_ceil(4));
    let march_scale = f64::from(width) * f64::from(height) / (f64::from(march_width) * f64::from(march_height));
    let march = if a.lut_only {
        None
    } else {
        let scene = bench_scene(Path::RayMarch, march_width, march_height)?;
        Some(time_frames(&gpu, &mut renderer, &scene, march_frames, false)?)
    };
    let passes = |p: &[(skyscatter_gpu::shaders::Pass, f64)]| {
        serde_json::Value::Object(p.iter().map(|(p, ms)| (p.label().to_string(), serde_json::json!(ms))).collect())
    };
    if a.json {
        let mut out = serde_json::json!({
            "adapter": gpu.adapter_name(),
            "width": width,
            "height": height,
            "timing": if lut.gpu_timestamps { "GPU timestamps, median" } else { "host clock around a blocking submit, median" },
            "lut_frames": lut_frames,
            "lut_frame_ms": lut.frame_ms,
            "lut_frame_host_ms": lut.host_frame_ms,
            "lut_passes_ms": passes(&lut.passes),
            "lut_passes_host_ms": passes(&lut.host_passes),
            "lut_view_compute_ms": view.compute_ms,
            "lut_view_display_ms": view.display_ms,
            "lut_sun_moving_display_ms": view.sun_moving_display_ms,
            "lut_sun_moving_stack_first_ms": view.sun_moving_stack_first_ms,
            "lut_sun_moving_stack_display_ms": view.sun_moving_stack_display_ms,
            "lut_sun_step_deg": SUN_STEP_DEG,
            "lut_view_timing": "host clock around a blocking submit, median; tables built once before",
            "environment": {
                "size": env.size,
                "mips": skyscatter::environment_map::mip_count(env.size as usize),
                "steps": env.steps.len(),
                "frames": env_frames,
                "full_update_ms": env.full_update_ms,
                "largest_step_ms": env.largest_step_ms(),
                "largest_step": env.largest_step().map(|s| format!("{:?}", s.0)),
                "full_update_over_sky_frame": env.full_update_ms / view.display_ms,
                "largest_step_over_sky_frame": env.largest_step_ms() / view.display_ms,
                "timing": "host clock around a blocking submit, median; the sky frame is lut_view_display_ms",
            },
        });
        if let Some(march) = &march {
            out["raymarch_frames"] = serde_json::json!(march_frames);
            out["raymarch_frame_ms"] = serde_json::json!(march.frame_ms * march_scale);
            out["raymarch_over_lut"] = serde_json::json!(march.frame_ms * march_scale / lut.frame_ms);
            out["raymarch_frame_host_ms"] = serde_json::json!(march.host_frame_ms * march_scale);
            out["raymarch_scaled_from"] = serde_json::json!({
                "width": march_width,
                "height": march_height,
                "frame_ms": march.frame_ms,
                "frame_host_ms": march.host_frame_ms,
                "passes_ms": passes(&march.passes),
                "scale": march_scale,
                "how": "the whole frame measured at this size, times the pixel ratio (an upper bound: the tables do not grow with the picture)",
            });
        }
        println!("{out}");
    } else {
        let timing = if lut.gpu_timestamps { "GPU timestamps" } else { "host clock (no timestamp queries)" };
        println!(
            "skyscatter bench --gpu (earth preset, {width}×{height}, every table rebuilt per frame; {timing}, medians)"
        );
        println!("  adapter: {}", gpu.adapter_name());
        let print = |t: &PathTimings, frames: usize| {
            let name = match t.path {
                Path::Lut => "LUT path",
                Path::RayMarch => "ray-march path",
            };
            println!("  {name} ({frames} frames)");
            for (k, (p, ms)) in t.passes.iter().enumerate() {
                match t.host_passes.get(k) {
                    Some((_, host)) => {
                        println!("    {:<30} {:>10.3} ms   alone, host clock {:>10.3} ms", p.label(), ms, host)
                    }
                    None => println!("    {:<30} {:>10.3} ms", p.label(), ms),
                }
            }
            println!("    {:<30} {:>10.3} ms", "whole frame", t.frame_ms);
            println!("    {:<30} {:>10.3} ms", "whole frame, host clock", t.host_frame_ms);
        };
        print(&lut, lut_frames);
        println!("  LUT path, tables kept ({lut_frames} frames, host clock)");
        println!("    {:<30} {:>10.3} ms", "per-pixel compute pass", view.compute_ms);
        println!("    {:<30} {:>10.3} ms", "per-pixel render pass (8-bit)", view.display_ms);
        println!("    {:<30} {:>10.3} ms", format!("sun +{SUN_STEP_DEG}° per frame"), view.sun_moving_display_ms);
        println!("    {:<30} {:>10.3} ms", "  from the stack, first frame", view.sun_moving_stack_first_ms);
        println!("    {:<30} {:>10.3} ms", "  from the stack, after it", view.sun_moving_stack_display_ms);
        println!(
            "  environment, {0}² × 6 with {1} mips and SH ({env_frames} frames, host clock)",
            env.size,
            skyscatter::environment_map::mip_count(env.size as usize)
        );
        println!(
            "    {:<30} {:>10.3} ms   {:.2}× the sky frame",
            "full update",
            env.full_update_ms,
            env.full_update_ms / view.display_ms
        );
        println!(
            "    {:<30} {:>10.3} ms   {:.2}× the sky frame ({} steps; the largest: {:?})",
            "largest time slice (one step)",
            env.largest_step_ms(),
            env.largest_step_ms() / view.display_ms,
            env.steps.len(),
            env.largest_step().map(|s| s.0)
        );
        let sum: f64 = env.steps.iter().map(|s| s.1).sum();
        println!("    {:<30} {:>10.3} ms", "all steps, one per submit", sum);
        if let Some(march) = &march {
            print(march, march_frames);
            println!(
                "  ray march at {march_width}×{march_height}, × {march_scale:.1} for {width}×{height}: {:.1} ms, {:.1}× the LUT frame",
                march.frame_ms * march_scale,
                march.frame_ms * march_scale / lut.frame_ms
            );
        }
    }
    Ok(())
}
