//! `skyscatter validate`: every case of the CDISORT reference data through the model, with the
//! error statistics per case and overall, pass/fail against the accuracy bounds, and a report
//! with plots (SVG, written by this module).

use crate::cli::{progress_bar, ValidateArgs};
use skyscatter::geometry::ray_sphere_segment;
use skyscatter::scene::MultipleScatteringMode;
use skyscatter::transmittance::{beer_lambert, optical_depth, LIGHT_PATH_SEGMENTS};
use skyscatter::units::{Direction, Position, DEG};
use skyscatter::validation::{cpu_radiance, evaluate, seeded_subset, ErrorStats, ReferenceData, Row, Sensor};
use skyscatter::{presets, Error};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The bounds a mode must meet (RMS, max), where the accuracy requirements set one.
fn bounds(mode: MultipleScatteringMode) -> Option<(f64, f64)> {
    match mode {
        MultipleScatteringMode::Reference => Some((0.01, 0.03)),
        MultipleScatteringMode::Lut => Some((0.03, 0.08)),
        _ => None,
    }
}

/// One mode's results.
pub struct ModeResult {
    pub mode: MultipleScatteringMode,
    /// "CPU" or "GPU".
    pub device: &'static str,
    pub model: Vec<f64>,
    pub seconds: f64,
}

/// The case key of a row: (sensor, set, wavelength, sun zenith).
type CaseKey = (Sensor, char, u64, u64);

fn case_key(r: &Row) -> CaseKey {
    (r.sensor, r.set, r.wavelength_nm.to_bits(), r.sun_zenith_deg.to_bits())
}

fn stats(rows: &[Row], model: &[f64], filter: impl Fn(&Row) -> bool) -> ErrorStats {
    ErrorStats::from_errors(
        rows.iter()
            .zip(model)
            .filter(|(r, m)| r.included() && m.is_finite() && filter(r))
            .map(|(r, m)| m / r.radiance - 1.0),
    )
}

/// Direct-beam check: max relative error against `direct.csv`.
fn direct_error(data: &ReferenceData) -> Result<(f64, usize), Error> {
    let scene = presets::scene("earth-reference")?;
    let atmosphere = scene.bodies[0].atmosphere.clone().expect("earth-reference has air");
    let (mut worst, mut n) = (0.0f64, 0);
    for (wavelength_nm, sun_zenith_deg, expected) in data.direct_rows()? {
        let Some(c) = scene.wavelengths_nm.iter().position(|w| *w == wavelength_nm) else { continue };
        let x = Position::new(0.0, 0.0, atmosphere.bottom_radius);
        let omega = Direction::new((sun_zenith_deg * DEG).sin(), 0.0, (sun_zenith_deg * DEG).cos());
        let Some((t0, t1)) = ray_sphere_segment(x, omega, Position::ZERO, atmosphere.top_radius) else { continue };
        let t = beer_lambert(optical_depth(&atmosphere, x, omega, t0, t1, LIGHT_PATH_SEGMENTS))[c];
        worst = worst.max((t / expected - 1.0).abs());
        n += 1;
    }
    Ok((worst, n))
}

pub fn run(a: ValidateArgs) -> Result<(), Error> {
    let data = match &a.reference {
        Some(dir) => ReferenceData::from_dir(dir)?,
        None => ReferenceData::embedded(),
    };
    let rows = data.rows()?;
    let selection: Vec<usize> = match a.subset {
        Some(n) => seeded_subset(&rows, n, 2026),
        None => (0..rows.len()).collect(),
    };
    let mut results = Vec::new();
    let mut gpu = crate::radiance::GpuSampler(None);
    for &m in &a.modes {
        let mode: MultipleScatteringMode = m.into();
        let bar = progress_bar(4, a.quiet, &format!("validate {mode}"));
        let start = Instant::now();
        let model = evaluate(&rows, &selection, mode, |scene, rays| {
            let v = if a.gpu { gpu_radiance(&mut gpu, scene, rays) } else { cpu_radiance(scene, rays) };
            bar.inc(1);
            v
        })?;
        bar.finish_and_clear();
        results.push(ModeResult {
            mode,
            device: if a.gpu { "GPU" } else { "CPU" },
            model,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
    let (direct_max, direct_rows) = direct_error(&data)?;
    let mut text = summary(&rows, &results, direct_max, direct_rows);
    if let Some(n) = a.subset {
        text.insert_str(0, &format!("Directions: a fixed seeded subset of {n} per case (sensor, set, sun zenith), all three wavelengths.\n\n"));
    }
    print!("{text}");
    if let Some(report) = &a.report {
        // The command that wrote it, with the flags that change what it holds.
        let mut command = format!("skyscatter validate --report {}", report.display());
        if a.gpu {
            command.push_str(" --gpu");
        }
        if let Some(n) = a.subset {
            command.push_str(&format!(" --subset {n}"));
        }
        write_report(report, &command, &rows, &results, &text)?;
        eprintln!("wrote {}", report.display());
    }
    let failed = results.iter().any(|r| {
        bounds(r.mode).is_some_and(|(rms, max)| {
            [Sensor::Ground, Sensor::TopOfAtmosphere].iter().any(|&s| {
                let st = stats(&rows, &r.model, |row| row.sensor == s);
                st.count > 0 && (st.rms > rms || st.max_abs > max)
            })
        })
    }) || direct_max > 1e-4;
    if failed {
        return Err(Error::Output("validation failed: a mode is outside its bounds (see above)".into()));
    }
    Ok(())
}

/// The GPU model: the ray-query pass of the GPU renderer. In the reference mode the GPU gives
/// the deterministic part (single scattering, direct sun on the ground) and the CPU path tracer
/// adds every higher order, as `Context::radiance` does on the CPU.
fn gpu_radiance(
    gpu: &mut crate::radiance::GpuSampler,
    scene: skyscatter::Scene,
    rays: &[(Position, Direction)],
) -> Result<Vec<glam::DVec3>, Error> {
    use rayon::prelude::*;
    if scene.render.multiple_scattering != MultipleScatteringMode::Reference {
        return gpu.sample(&skyscatter::Context::new(scene)?, rays);
    }
    let mut single = scene.clone();
    single.render.multiple_scattering = MultipleScatteringMode::None;
    // The path tracer gathers the sky's light on the ground: leave the table's out.
    single.render.ground_sky_irradiance = false;
    let deterministic = gpu.sample(&skyscatter::Context::new(single)?, rays)?;
    let ctx = skyscatter::Context::new(scene)?;
    Ok(rays
        .par_iter()
        .zip(deterministic)
        .map(|(&(o, d), l1)| {
            let e = ctx.multiple_scattering_reference(ctx.snap_to_surface(o), d, l1, &ctx.reference);
            l1 + glam::DVec3::new(e[0].mean, e[1].mean, e[2].mean)
        })
        .collect())
}

/// The text tables: per case, per file and overall, per mode.
fn summary(rows: &[Row], results: &[ModeResult], direct_max: f64, direct_rows: usize) -> String {
    let mut keys: Vec<CaseKey> = Vec::new();
    for r in rows {
        if !keys.contains(&case_key(r)) {
            keys.push(case_key(r));
        }
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Relative error e = L/L_ref − 1 over view zenith ≤ 60° (ground) and nadir ≤ 50° (top), ≥ 3° from the sun.\n"
    );
    for r in results {
        let _ = writeln!(s, "mode {} on the {} ({:.1} s)", r.mode, r.device, r.seconds);
        let _ = writeln!(s, "| file | set | λ nm | θ0 | bias | RMS | max | n |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for k in &keys {
            let st = stats(rows, &r.model, |row| case_key(row) == *k);
            if st.count == 0 {
                continue;
            }
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:+.2}% | {:.2}% | {:.2}% | {} |",
                k.0.name(),
                k.1,
                f64::from_bits(k.2),
                f64::from_bits(k.3),
                100.0 * st.bias,
                100.0 * st.rms,
                100.0 * st.max_abs,
                st.count
            );
        }
        for sensor in [Sensor::Ground, Sensor::TopOfAtmosphere] {
            let st = stats(rows, &r.model, |row| row.sensor == sensor);
            let verdict = match bounds(r.mode) {
                Some((rms, max)) if st.count > 0 => {
                    if st.rms <= rms && st.max_abs <= max {
                        format!("PASS (bounds RMS ≤ {:.0}%, max ≤ {:.0}%)", rms * 100.0, max * 100.0)
                    } else {
                        format!("FAIL (bounds RMS ≤ {:.0}%, max ≤ {:.0}%)", rms * 100.0, max * 100.0)
                    }
                }
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "| **{} overall** | | | | {:+.2}% | {:.2}% | {:.2}% | {} | {verdict}",
                sensor.name(),
                100.0 * st.bias,
                100.0 * st.rms,
                100.0 * st.max_abs,
                st.count
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "direct beam: max relative error {direct_max:.2e} over {direct_rows} rows of direct.csv ({})\n",
        if direct_max <= 1e-4 { "PASS, bound 1e-4" } else { "FAIL, bound 1e-4" }
    );
    s
}

/// Markdown report plus SVG plots in the report's folder.
fn write_report(path: &Path, command: &str, rows: &[Row], results: &[ModeResult], summary: &str) -> Result<(), Error> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::Io { path: dir.display().to_string(), source: e })?;
    // Plots of a GPU run get their own names, so both reports can sit in one folder.
    let prefix = if results.iter().any(|r| r.device == "GPU") { "gpu-" } else { "" };
    let mut md = String::new();
    let _ = writeln!(md, "# Validation against CDISORT{}\n", if prefix.is_empty() { "" } else { ", on the GPU" });
    let _ = writeln!(md, "Written by `{command}`. The reference is the CDISORT (DISORT 4) solution in `crates/skyscatter/data/disort/`: pseudo-spherical, 32 streams, 200 layers, for the `earth-reference` atmosphere (Rayleigh, HG g = 0.8 aerosol, ozone), ground albedo 0 (set A) or 0.3 (set B), unit solar irradiance, diffuse radiance only.\n");
    let _ = writeln!(md, "## Summary\n\n{summary}");
    let _ = writeln!(md, "{}", EXPLANATION);
    let _ = writeln!(md, "## Principal plane\n\nRadiance against view angle in the principal plane (left: toward the sun's azimuth, Δφ = 0; right: away, Δφ = 180°). Lines: CDISORT; markers: skyscatter modes.\n");
    for sensor in [Sensor::Ground, Sensor::TopOfAtmosphere] {
        for set in ['A', 'B'] {
            for t0 in [30.0, 60.0] {
                let name = format!("{prefix}principal-{}-{set}-{t0}.svg", sensor.name());
                let svg = principal_plane_svg(rows, results, sensor, set, t0);
                std::fs::write(dir.join(&name), svg).map_err(|e| Error::Io { path: name.clone(), source: e })?;
                let _ = writeln!(md, "![{} set {set} θ0 {t0}°]({name})", sensor.name());
            }
        }
    }
    let _ = writeln!(md, "\n## Error maps\n\nRelative error per direction (view zenith or nadir outward, relative azimuth around), each panel one wavelength; red: skyscatter brighter, blue: darker, full colour at ±5 %. Grey cells are outside the statistics (beyond 60°/50°, or within 3° of the sun).\n");
    for r in results {
        for sensor in [Sensor::Ground, Sensor::TopOfAtmosphere] {
            for set in ['A', 'B'] {
                for t0 in [30.0, 60.0] {
                    let name = format!("{prefix}errors-{}-{}-{set}-{t0}.svg", r.mode, sensor.name());
                    let svg = error_map_svg(
                        rows,
                        &r.model,
                        sensor,
                        set,
                        t0,
                        &format!("{} · {} · set {set} · θ0 {t0}°", r.mode, sensor.name()),
                    );
                    std::fs::write(dir.join(&name), svg).map_err(|e| Error::Io { path: name.clone(), source: e })?;
                    let _ = writeln!(md, "![{}]({name})", name);
                }
            }
        }
    }
    skyscatter::output::write_text(path, &md)
}

const EXPLANATION: &str = "## What the differences are

* **`reference`** (march for single scattering, seeded path tracing for all higher orders, full
  spherical geometry) sits about 0.5 % below CDISORT with a sign that does not change and a size
  that grows toward the horizon. That is the geometry difference the reference README predicts
  between a pseudo-spherical solver and a spherical one: lines of sight in the reference are
  straight lines in a slab with slant factor 1/|μ|, while ours cross the curved shell, which holds
  less air along a slanted path (≤ 0.3 % at 40°, 0.9 % at 60° for single scattering). The Monte
  Carlo noise is held below 0.1 % of the radiance, so it is not the cause.
* **`lut`** (Hillaire 2020, extended) is a little bright in blue and at the anti-solar side: its
  assumption that light scattered twice or more arrives isotropically, with the sun's zenith angle
  of the point itself, over-weights the bright forward lobe's contribution in the multiple
  scattering. Lighting the ground with the sky's own diffuse light (not only the direct sun, as
  published) is what keeps the top of the atmosphere over a bright ground (set B) within a few
  percent: without it the top is 8–19 % dark.
* **`approx`** is the design writeup's heuristic (Algorithm 3): a soft ambient term weighted by
  density, height and transmitted light, its gain tuned once on this atmosphere at θ0 = 30° over
  a black ground. It has no term for light reflected by the ground, so over the albedo-0.3 ground
  (set B) the sky seen from below is 15–25 % dark; over a black ground (set A) it is within a few
  percent, darker at θ0 = 60° where the real multiple scattering is a larger share.
";

fn svg_header(w: f64, h: f64) -> String {
    format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n")
}

const MODE_COLOURS: [&str; 4] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd"];
const WAVELENGTH_COLOURS: [(f64, &str); 3] = [(680.0, "#b2182b"), (550.0, "#4d9221"), (440.0, "#2166ac")];

/// Radiance against signed view angle (−θ at Δφ = 180°, +θ at Δφ = 0) on a log scale.
fn principal_plane_svg(rows: &[Row], results: &[ModeResult], sensor: Sensor, set: char, t0: f64) -> String {
    let (w, h, ml, mr, mt, mb) = (560.0, 340.0, 60.0, 130.0, 30.0, 40.0);
    let pick = |r: &Row| {
        r.sensor == sensor
            && r.set == set
            && r.sun_zenith_deg == t0
            && (r.relative_azimuth_deg == 0.0 || r.relative_azimuth_deg == 180.0)
    };
    let signed = |r: &Row| if r.relative_azimuth_deg == 0.0 { r.view_zenith_deg } else { -r.view_zenith_deg };
    let values: Vec<f64> = rows.iter().filter(|r| pick(r)).map(|r| r.radiance).collect();
    let (lo, hi) = values.iter().fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let (llo, lhi) = ((lo * 0.8).log10(), (hi * 1.25).log10());
    let x = |a: f64| ml + (a + 80.0) / 160.0 * (w - ml - mr);
    let y = |v: f64| mt + (lhi - v.max(1e-12).log10()) / (lhi - llo) * (h - mt - mb);
    let mut s = svg_header(w, h);
    let _ = writeln!(
        s,
        "<text x=\"{ml}\" y=\"18\">{} · set {set} · θ0 {t0}° · radiance (sr⁻¹, log) vs view angle (°)</text>",
        sensor.name()
    );
    let _ = writeln!(
        s,
        "<rect x=\"{ml}\" y=\"{mt}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888\"/>",
        w - ml - mr,
        h - mt - mb
    );
    for a in (-80..=80).step_by(20) {
        let xa = x(a as f64);
        let _ = writeln!(s, "<line x1=\"{xa}\" y1=\"{}\" x2=\"{xa}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{xa}\" y=\"{}\" text-anchor=\"middle\">{a}</text>", mt, h - mb, h - mb + 14.0);
    }
    let mut decade = llo.floor();
    while decade <= lhi {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powf(decade);
            if v.log10() >= llo && v.log10() <= lhi {
                let yv = y(v);
                let _ = writeln!(s, "<line x1=\"{ml}\" y1=\"{yv}\" x2=\"{}\" y2=\"{yv}\" stroke=\"#eee\"/><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{v:.0e}</text>", w - mr, ml - 4.0, yv + 4.0);
            }
        }
        decade += 1.0;
    }
    for (wl, colour) in WAVELENGTH_COLOURS {
        let mut pts: Vec<(f64, f64, usize)> = rows
            .iter()
            .enumerate()
            .filter(|(_, r)| pick(r) && r.wavelength_nm == wl)
            .map(|(i, r)| (signed(r), r.radiance, i))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts.dedup_by(|a, b| a.0 == b.0);
        let path: Vec<String> = pts.iter().map(|p| format!("{:.1},{:.1}", x(p.0), y(p.1))).collect();
        let _ = writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>",
            path.join(" ")
        );
        for (k, r) in results.iter().enumerate() {
            for p in &pts {
                let m = r.model[p.2];
                if m.is_finite() {
                    let (cx, cy) = (x(p.0), y(m));
                    let _ = writeln!(
                        s,
                        "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"2.2\" fill=\"none\" stroke=\"{}\"/>",
                        MODE_COLOURS[k % 4]
                    );
                }
            }
        }
    }
    let mut ly = mt + 10.0;
    for (wl, colour) in WAVELENGTH_COLOURS {
        let _ = writeln!(s, "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{colour}\" stroke-width=\"1.5\"/><text x=\"{}\" y=\"{}\">CDISORT {wl} nm</text>", w - mr + 8.0, w - mr + 28.0, w - mr + 32.0, ly + 4.0);
        ly += 16.0;
    }
    for (k, r) in results.iter().enumerate() {
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{ly}\" r=\"3\" fill=\"none\" stroke=\"{}\"/><text x=\"{}\" y=\"{}\">{}</text>",
            w - mr + 18.0,
            MODE_COLOURS[k % 4],
            w - mr + 32.0,
            ly + 4.0,
            r.mode
        );
        ly += 16.0;
    }
    s.push_str("</svg>\n");
    s
}

/// Polar error map: one panel per wavelength, radius = view angle, angle = relative azimuth
/// (mirrored, the field being symmetric about the solar plane).
fn error_map_svg(rows: &[Row], model: &[f64], sensor: Sensor, set: char, t0: f64, title: &str) -> String {
    let (pw, w, h) = (200.0, 620.0, 250.0);
    let mut s = svg_header(w, h);
    let _ = writeln!(s, "<text x=\"10\" y=\"16\">{title}</text>");
    for (panel, (wl, _)) in WAVELENGTH_COLOURS.iter().enumerate() {
        let (cx, cy, rmax) = (10.0 + pw * panel as f64 + pw / 2.0, 142.0, 88.0);
        let _ = writeln!(s, "<text x=\"{cx}\" y=\"34\" text-anchor=\"middle\" font-weight=\"bold\">{wl} nm</text>");
        let cells: Vec<(usize, &Row)> = rows
            .iter()
            .enumerate()
            .filter(|(_, r)| r.sensor == sensor && r.set == set && r.sun_zenith_deg == t0 && r.wavelength_nm == *wl)
            .collect();
        let max_angle = cells.iter().map(|c| c.1.view_zenith_deg).fold(0.0, f64::max).max(1.0);
        let step_t = if sensor == Sensor::Ground { 5.0 } else { 10.0 };
        for (i, r) in cells {
            let m = model[i];
            let colour = if !m.is_finite() || !r.included() {
                "#dddddd".to_string()
            } else {
                let e = ((m / r.radiance - 1.0) / 0.05).clamp(-1.0, 1.0);
                let (rr, gg, bb) = if e >= 0.0 {
                    (255.0, 255.0 * (1.0 - e), 255.0 * (1.0 - e))
                } else {
                    (255.0 * (1.0 + e), 255.0 * (1.0 + e), 255.0)
                };
                format!("rgb({},{},{})", rr as u8, gg as u8, bb as u8)
            };
            for side in [1.0, -1.0] {
                let r0 = ((r.view_zenith_deg - step_t / 2.0).max(0.0)) / max_angle * rmax;
                let r1 = ((r.view_zenith_deg + step_t / 2.0) / max_angle * rmax).min(rmax);
                let a0 = (r.relative_azimuth_deg - 7.5).max(0.0) * DEG * side;
                let a1 = (r.relative_azimuth_deg + 7.5).min(180.0) * DEG * side;
                let p = |rad: f64, a: f64| (cx + rad * a.sin(), cy - rad * a.cos());
                let (p0, p1, p2, p3) = (p(r0, a0), p(r1, a0), p(r1, a1), p(r0, a1));
                let _ = writeln!(
                    s,
                    "<polygon points=\"{:.1},{:.1} {:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{colour}\" stroke=\"{colour}\" stroke-width=\"0.3\"/>",
                    p0.0, p0.1, p1.0, p1.1, p2.0, p2.1, p3.0, p3.1
                );
            }
        }
        let _ = writeln!(
            s,
            "<text x=\"{cx}\" y=\"{}\" text-anchor=\"middle\" fill=\"#555\">sun azimuth ↑</text>",
            cy - rmax - 6.0
        );
    }
    let _ = writeln!(s, "<text x=\"10\" y=\"{}\" fill=\"#555\">radius: view angle 0–{}°; colour: e from −5 % (blue) to +5 % (red)</text>", h - 8.0, if sensor == Sensor::Ground { 80 } else { 70 });
    s.push_str("</svg>\n");
    s
}
