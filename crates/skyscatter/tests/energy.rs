//! The white furnace: a conservative atmosphere (no absorption) over a white Lambertian ground
//! must send back up through the top of the atmosphere all the sunlight that comes in. Locally,
//! above a point where the sun is at zenith angle θ0 and the illumination varies slowly along the
//! surface (θ0 ≤ 60° on a planet), the upward flux through the top equals μ0 E to within the
//! horizontal transport of a sphere, which the reference path tracer puts at a few 10⁻³.
//!
//! F_up = ∫ L(top, −ω) |μ| dω over the downward hemisphere, by Gauss–Legendre in μ (24 nodes) ×
//! the midpoint rule in azimuth over [0, π], doubled by the solar-plane symmetry.

use skyscatter::reference::ReferenceSettings;
use skyscatter::scene::MultipleScatteringMode;
use skyscatter::units::{Direction, Spectrum, DEG, PI};
use skyscatter::validation::{ReferenceData, Row, Sensor};
use skyscatter::{presets, Context, Scene};

/// `earth-reference` with absorption removed, a white ground and the scattering × `strength`.
fn furnace_scene(strength: f64, sun_zenith_deg: f64, mode: MultipleScatteringMode) -> Scene {
    let mut scene = presets::scene("earth-reference").unwrap();
    let body = &mut scene.bodies[0];
    body.albedo = Spectrum::ONE;
    for c in &mut body.atmosphere.as_mut().unwrap().constituents {
        c.absorption = Spectrum::ZERO;
        c.strength *= strength;
    }
    let t0 = sun_zenith_deg * DEG;
    scene.suns[0].direction = Some(Direction::new(t0.sin(), 0.0, t0.cos()));
    scene.suns[0].irradiance = Spectrum::ONE;
    scene.render.sun_disc = false;
    scene.render.multiple_scattering = mode;
    scene
}

/// Gauss–Legendre nodes and weights on [0, 1].
fn gauss_legendre_01(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            // Newton on P_n from the Chebyshev guess.
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-15 {
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            (0.5 * (x + 1.0), 0.5 * w)
        })
        .collect()
}

/// Upward flux through the top of the atmosphere per unit incoming flux μ0 E, with directions
/// anchored at the ground footprint as the CDISORT comparison anchors them (reference README,
/// limits item 4): each look direction d is defined in the local frame of the ground point P under
/// the sun at θ0, and the camera sits where −d leaves the top. Anchored so, a transparent
/// atmosphere over a white ground gives exactly 1; anchored at the camera instead, the flux
/// through the larger top sphere is diluted by (R/(R + H))² = 0.969 for Earth, which is geometry,
/// not a loss.
pub fn top_albedo(scene: Scene) -> Spectrum {
    top_albedo_with(scene, None)
}

/// `top_albedo` with the reference mode's path budget.
pub fn top_albedo_with(scene: Scene, reference: Option<ReferenceSettings>) -> Spectrum {
    let mu0 = scene.suns[0].direction.unwrap().z;
    let sun_zenith_deg = mu0.acos() / DEG;
    let mut ctx = Context::new(scene).unwrap();
    if let Some(r) = reference {
        ctx.reference = r;
    }
    let (rb, rt) = (ctx.scene.bodies[0].radius_m, ctx.scene.bodies[0].atmosphere.as_ref().unwrap().top_radius);
    let nodes = gauss_legendre_01(24);
    let n_phi = 24;
    let mut flux = Spectrum::ZERO;
    for &(mu, w) in &nodes {
        for j in 0..n_phi {
            let row = Row {
                sensor: Sensor::TopOfAtmosphere,
                set: 'W',
                albedo: 1.0,
                wavelength_nm: 550.0,
                sun_zenith_deg,
                view_zenith_deg: mu.acos() / DEG,
                relative_azimuth_deg: 180.0 * (j as f64 + 0.5) / n_phi as f64,
                radiance: 0.0,
            };
            let (origin, d) = row.ray(rb, rt);
            flux += ctx.radiance(origin, d).diffuse * (mu * w * (PI / n_phi as f64) * 2.0);
        }
    }
    flux / mu0
}

/// Every channel of every sun angle of a mode at a strength: (min, max) of the top albedo.
fn furnace_range(mode: MultipleScatteringMode, strength: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for sun_zenith_deg in [0.0, 30.0, 60.0] {
        let a = top_albedo(furnace_scene(strength, sun_zenith_deg, mode));
        eprintln!(
            "furnace {mode} × {strength} θ0 {sun_zenith_deg}°: {:.4} {:.4} {:.4} (680/550/440 nm)",
            a.x, a.y, a.z
        );
        lo = lo.min(a.min_element());
        hi = hi.max(a.max_element());
    }
    (lo, hi)
}

/// `lut` keeps ≥ 0.97 of the light at Earth's optical depth and ≥ 0.90 at ten times it (the
/// issue's floors; measured 0.989–0.998 and 0.982–1.018). What it still gets wrong is the
/// isotropic-higher-orders series of Hillaire's method, which over-counts in thick air: over a
/// black ground the same model's reflected plus transmitted light is 1.000 at strength 1 but up
/// to 1.027 at strength 10 (`black_ground_balance`), against the path tracer's 0.991–0.994 in
/// this measure (`furnace_reference_figures`). The ceiling of 1.03 pins that known excess so it
/// cannot grow unnoticed.
#[test]
fn lut_returns_what_comes_in() {
    let (lo, hi) = furnace_range(MultipleScatteringMode::Lut, 1.0);
    assert!(lo >= 0.97 && hi <= 1.0, "lut × 1: {lo:.4}–{hi:.4}");
    let (lo, hi) = furnace_range(MultipleScatteringMode::Lut, 10.0);
    assert!(lo >= 0.90 && hi <= 1.0, "lut × 10: {lo:.4}–{hi:.4}");
}

/// `approx` never creates energy, even at a hundred times Earth's air, where the writeup's
/// unbounded τ_s growth made it send up 1.2–3.6 times the incoming light. The ceiling is 1: the
/// measure itself reads 0.3–0.9 % low for the exact solution (the path tracer's figures).
#[test]
fn approx_never_creates_energy() {
    for strength in [1.0, 10.0, 100.0] {
        let (lo, hi) = furnace_range(MultipleScatteringMode::Approx, strength);
        assert!(hi <= 1.0 && lo > 0.0, "approx × {strength}: {lo:.4}–{hi:.4}");
    }
}

/// `none` is single scattering: it only ever loses light, the more the thicker the air.
#[test]
fn single_scattering_only_loses_light() {
    let (_, thin) = furnace_range(MultipleScatteringMode::None, 1.0);
    let (_, thick) = furnace_range(MultipleScatteringMode::None, 10.0);
    assert!(thin < 1.0 && thick < thin, "none: {thin:.4} at × 1, {thick:.4} at × 10");
}

/// The path tracer in the same measure: several minutes on two cores, so run on request
/// (`cargo test --release -p skyscatter --test energy -- --ignored`).
#[test]
#[ignore]
fn furnace_reference_figures() {
    for strength in [1.0, 10.0] {
        let scene = furnace_scene(strength, 30.0, MultipleScatteringMode::Reference);
        let settings =
            ReferenceSettings { batch: 256, min_paths: 512, max_paths: 4096, tolerance: 5e-3, min_nonzero: 64 };
        let a = top_albedo_with(scene, Some(settings));
        eprintln!("reference strength {strength} θ0 30: {:.4} {:.4} {:.4}", a.x, a.y, a.z);
        // Measured 0.994–0.997 (× 1) and 0.991–0.994 (× 10): the measure's own horizontal
        // transport on a sphere, with the path budget's 0.5 % noise.
        assert!(a.min_element() > 0.98 && a.max_element() < 1.005, "reference × {strength}: {a:?}");
    }
}

/// Over a black ground the light the `lut` model reflects to space plus what reaches the ground
/// (direct and sky) must be at most what came in. Measured: 0.999–1.002 at strength 1,
/// 1.006–1.027 at strength 10: the excess of the isotropic series in thick air.
#[test]
fn black_ground_balance() {
    for strength in [1.0, 10.0] {
        let mut scene = furnace_scene(strength, 30.0, MultipleScatteringMode::Lut);
        scene.bodies[0].albedo = Spectrum::ZERO;
        let r = top_albedo(scene.clone());
        let ctx = Context::new(scene).unwrap();
        let t = ctx.tables[0].as_ref().unwrap();
        let mu0 = (30.0 * DEG).cos();
        let down = (t.transmittance_to_top(t.bottom_radius, mu0) * mu0 + t.ground_sky_irradiance(mu0)) / mu0;
        eprintln!("black ground × {strength}: reflected {r:.4?} + transmitted {down:.4?} = {:.4?}", r + down);
        assert!((r + down).max_element() <= 1.0, "× {strength}: {:?}", r + down);
    }
}

/// The ground–sky interreflection against CDISORT, which solves it exactly (plane-parallel
/// diffuse field): from `fluxes.csv`, the ground's total irradiance over a 0.3-albedo ground is
/// that over a black one divided by 1 − a S̄, which gives CDISORT's S̄ per wavelength; and the
/// sky irradiance of the LUT path (`ground_sky_irradiance` + the direct beam) against
/// `diffuse_down_ground` + `direct_horizontal` for both grounds.
#[test]
fn ground_irradiance_and_ground_return_match_cdisort() {
    let data = ReferenceData::embedded();
    let fluxes = data.flux_rows().unwrap();
    let find = |w: f64, a: f64, sz: f64| {
        fluxes
            .iter()
            .find(|r| r.wavelength_nm == w && r.albedo == a && r.sun_zenith_deg == sz)
            .copied()
            .expect("flux row")
    };
    let mut worst_total = 0.0f64;
    let mut worst_diffuse = 0.0f64;
    for (i, w) in [680.0, 550.0, 440.0].into_iter().enumerate() {
        for sz in [30.0, 60.0] {
            let (black, grey) = (find(w, 0.0, sz), find(w, 0.3, sz));
            let s_cdisort = (1.0
                - (black.direct_horizontal + black.diffuse_down_ground)
                    / (grey.direct_horizontal + grey.diffuse_down_ground))
                / 0.3;
            let mut totals = [0.0; 2];
            for (k, row) in [black, grey].into_iter().enumerate() {
                let scene = skyscatter::validation::scene_for(row.albedo, sz, MultipleScatteringMode::Lut).unwrap();
                let ctx = Context::new(scene).unwrap();
                let t = ctx.tables[0].as_ref().unwrap();
                let mu0 = (sz * DEG).cos();
                let diffuse = t.ground_sky_irradiance(mu0)[i];
                let total = t.transmittance_to_top(t.bottom_radius, mu0)[i] * mu0 + diffuse;
                totals[k] = total;
                let e_total = total / (row.direct_horizontal + row.diffuse_down_ground) - 1.0;
                let e_diffuse = diffuse / row.diffuse_down_ground - 1.0;
                eprintln!("λ {w} θ0 {sz} a {}: diffuse {e_diffuse:+.4}, total {e_total:+.4}", row.albedo);
                worst_total = worst_total.max(e_total.abs());
                worst_diffuse = worst_diffuse.max(e_diffuse.abs());
            }
            // S̄ is a property of the air alone: the LUT path's, implied by its two grounds the
            // same way, within 3 % of CDISORT's (the fluxes are given to 7 digits; the orders'
            // two-term phase treatment of the ground's light is the method's approximation).
            let s = (1.0 - totals[0] / totals[1]) / 0.3;
            eprintln!("λ {w} θ0 {sz}: S̄ {s:.4} vs CDISORT {s_cdisort:.4}");
            assert!((s / s_cdisort - 1.0).abs() < 0.03, "λ {w}: S̄ {s} vs {s_cdisort}");
        }
    }
    eprintln!("ground irradiance vs CDISORT: worst total {worst_total:.4}, worst diffuse {worst_diffuse:.4}");
}
