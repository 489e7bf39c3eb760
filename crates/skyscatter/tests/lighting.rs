//! Light for a scene (`lighting.rs`): the beams against CDISORT's direct beam, the sky's
//! irradiance against CDISORT's diffuse flux, and the spherical harmonics against a quadrature
//! of the same sky.

use skyscatter::lighting::{beam_lights, cpu_panorama, panorama_scene, LightProbe, SkyLight};
use skyscatter::scene::MultipleScatteringMode;
use skyscatter::spherical_harmonics::{ShRadiance, COSINE_LOBE_TRUNCATION_NORM};
use skyscatter::units::{Direction, Spectrum, DEG, PI};
use skyscatter::validation::{scene_for, ReferenceData};
use skyscatter::{presets, Context, Scene};
use std::sync::atomic::AtomicBool;

static CANCEL: AtomicBool = AtomicBool::new(false);

/// The validation scene seen from the ground (CDISORT's sensor is at the surface).
fn ground_scene(albedo: f64, sun_zenith_deg: f64, mode: MultipleScatteringMode) -> Scene {
    let mut scene = scene_for(albedo, sun_zenith_deg, mode).unwrap();
    scene.observer.altitude_m = 0.0;
    scene
}

fn probe(scene: &Scene, width: u32) -> LightProbe {
    LightProbe::channels(scene, width, &mut |ctx| cpu_panorama(ctx, &CANCEL)).unwrap()
}

/// The beam at the ground is T_direct × the unit irradiance: against `direct.csv`, the exact
/// e^(−τ) along the spherical-shell path, sun zenith 0–80°. The transmittance LUT's bilinear
/// interpolation is within 1e-4 of the exact path there (`validate`'s direct figure, 6.7e-5).
#[test]
fn the_beam_at_the_ground_matches_the_direct_transmittance() {
    let rows = ReferenceData::embedded().direct_rows().unwrap();
    for &(w, sz, t_direct) in &rows {
        let c = [680.0, 550.0, 440.0].iter().position(|&l| l == w).unwrap();
        let ctx = Context::new(ground_scene(0.0, sz, MultipleScatteringMode::Lut)).unwrap();
        let beams = beam_lights(&ctx, ctx.scene.observer_position());
        let e = beams[0].irradiance[c];
        assert!((e - t_direct).abs() < 2e-4 * t_direct.max(0.05), "λ {w} θ0 {sz}: {e} vs {t_direct}");
        // Without refraction the beam comes from the sun's geometric direction.
        let t0 = sz * DEG;
        assert!((beams[0].direction - Direction::new(t0.sin(), 0.0, t0.cos())).length() < 1e-12);
    }
}

/// The sky's horizontal irradiance of `mode` against CDISORT's `diffuse_down_ground` (both
/// albedos, sun zenith 30° and 60°), on the validation scene changed by `adapt`: (RMS, max) of
/// the relative errors, and each error, printed per row.
fn sky_irradiance_errors(mode: MultipleScatteringMode, width: u32, adapt: fn(&mut Scene)) -> (f64, f64, Vec<f64>) {
    let fluxes = ReferenceData::embedded().flux_rows().unwrap();
    let mut errors = Vec::new();
    for albedo in [0.0, 0.3] {
        for sz in [30.0, 60.0] {
            let mut scene = ground_scene(albedo, sz, mode);
            adapt(&mut scene);
            let e = probe(&scene, width).sky.irradiance_horizontal;
            for (c, w) in [680.0, 550.0, 440.0].into_iter().enumerate() {
                let row = fluxes
                    .iter()
                    .find(|r| r.wavelength_nm == w && r.albedo == albedo && r.sun_zenith_deg == sz)
                    .unwrap();
                let error = e[c] / row.diffuse_down_ground - 1.0;
                eprintln!(
                    "a {albedo} θ0 {sz} λ {w}: {mode} {:.5e} CDISORT {:.5e} ({error:+.4})",
                    e[c], row.diffuse_down_ground
                );
                errors.push(error);
            }
        }
    }
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let max = errors.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    eprintln!("{mode} sky irradiance against CDISORT: RMS {:.2} %, max {:.2} %", 100.0 * rms, 100.0 * max);
    (rms, max, errors)
}

/// The LUT path's sky over the panorama against CDISORT. Bounds from the issue: RMS ≤ 3 %,
/// max ≤ 6 %. CDISORT's diffuse field is plane-parallel, which puts about 0.3–1 % of the
/// difference on the geometry at these sun angles.
#[test]
fn sky_irradiance_matches_cdisort_diffuse_flux() {
    let (rms, max, _) = sky_irradiance_errors(MultipleScatteringMode::Lut, 256, |_| {});
    assert!(rms <= 0.03 && max <= 0.06, "RMS {rms}, max {max}");
}

/// The reference path tracer's sky over a 64 × 32 panorama (2,048 directions, each to the
/// pictures' 1 % budget: the integral's noise is about 0.02 %) against CDISORT: the issue's
/// bound, RMS ≤ 2 % (measured 1.24 %). Every row is low, by 0.8–1.9 %, most in the red: see
/// the next test for why.
#[test]
fn reference_sky_irradiance_matches_cdisort_diffuse_flux() {
    let (rms, max, errors) = sky_irradiance_errors(MultipleScatteringMode::Reference, 64, |_| {});
    assert!(rms <= 0.02 && max <= 0.04, "RMS {rms}, max {max}");
    assert!(errors.iter().all(|e| *e < 0.0), "{errors:?}");
}

/// CDISORT is pseudo-spherical: its beam crosses a spherical shell but its diffuse field is
/// plane-parallel. The same atmosphere on a planet a thousand times larger (R = 6.36·10⁹ m, the
/// same 100 km of air) has a plane-parallel diffuse field, and there the reference path tracer
/// agrees with CDISORT to +0.3 … +0.9 % on this 64 × 32 panorama (+0.1 … +0.7 % at 128 × 64;
/// the beam's sec θ against the Chapman function at 60° is part of it), where on Earth it is
/// 0.8–1.9 % low: the deficit is the sphere's. Near the horizon a spherical sky's paths are finite (a few hundred km) where a
/// plane-parallel one's are endless, so it is darker there, most in the red where those paths
/// are optically thinnest. The bound, 1 % either side, is one the spherical run fails.
#[test]
fn the_reference_deficit_against_cdisort_is_the_spherical_geometry() {
    let (_, max, errors) = sky_irradiance_errors(MultipleScatteringMode::Reference, 64, |s| {
        let body = &mut s.bodies[0];
        let air = body.atmosphere.as_mut().unwrap();
        let depth = air.top_radius - body.radius_m;
        body.radius_m *= 1000.0;
        air.bottom_radius = body.radius_m;
        air.top_radius = body.radius_m + depth;
    });
    eprintln!("plane-parallel reference against CDISORT: {errors:+.4?}");
    assert!(max <= 0.01, "{errors:?}");
}

/// The LUT path's sky irradiance against the reference path tracer's (spherical both, the same
/// 64 × 32 panorama, so that the quadrature is common): the 1.5 % per channel, sun
/// zenith 0–80°, both grounds (measured at 128 × 64 from 0° to 80°: 0.987–0.999). Hillaire's
/// isotropic series was 0.972–1.031 here: 2–3 % low under a sun 80° from the zenith (the air
/// above a point is lit better than the point), and over the 0.3 ground 2–3 % high in the red
/// (the aerosols' forward scattering of the ground's light, treated as isotropic).
#[test]
fn lut_sky_irradiance_matches_the_reference() {
    let mut worst = 0.0f64;
    for albedo in [0.0, 0.3] {
        // The ends of the range, where the series erred most (about two minutes for the four).
        for sz in [0.0, 80.0] {
            let lut = probe(&ground_scene(albedo, sz, MultipleScatteringMode::Lut), 64).sky.irradiance_horizontal;
            let reference =
                probe(&ground_scene(albedo, sz, MultipleScatteringMode::Reference), 64).sky.irradiance_horizontal;
            let ratio = lut / reference;
            eprintln!("a {albedo} θ0 {sz}: lut / reference {:.4} {:.4} {:.4}", ratio.x, ratio.y, ratio.z);
            worst = worst.max((ratio - Spectrum::ONE).abs().max_element());
        }
    }
    assert!(worst <= 0.015, "worst {worst}");
}

/// The panorama's own quadrature of the irradiance on a surface facing `n`.
fn quadrature_irradiance(width: u32, height: u32, pixels: &[[f32; 3]], n: Direction) -> Spectrum {
    let mut e = Spectrum::ZERO;
    for j in 0..height {
        let omega = skyscatter::lighting::equirect_pixel_solid_angle(j, width, height);
        for i in 0..width {
            let d = skyscatter::lighting::equirect_direction(i, j, width, height);
            let p = pixels[(j * width + i) as usize];
            e += Spectrum::new(p[0] as f64, p[1] as f64, p[2] as f64) * (omega * n.dot(d).max(0.0));
        }
    }
    e
}

/// The irradiance from the nine coefficients against the panorama's quadrature, for normals over
/// the sphere, on skies from the ground (low and high sun), from an aircraft (the ground below
/// fills half the sphere) and from orbit (a thin bright arc below the horizon). The truncation at
/// l = 2 is bounded for every sky by ‖L − L₂‖ · ‖K − K₂‖ (`spherical_harmonics.rs`), with ‖L − L₂‖
/// the sky's energy beyond l = 2 measured on the same panorama; 0.5 % of the mean irradiance is
/// added for the panorama's discrete inner product (its basis is orthonormal to ~1e-4).
#[test]
fn spherical_harmonics_irradiance_matches_the_quadrature() {
    let mut cases = Vec::new();
    for elevation in [2.0, 30.0, 70.0] {
        let mut s = presets::scene("earth").unwrap();
        s.suns[0].elevation_deg = elevation;
        cases.push((format!("earth, sun {elevation}°"), s));
    }
    cases.push(("aircraft".into(), presets::scene("aircraft").unwrap()));
    cases.push(("earth-orbit".into(), presets::scene("earth-orbit").unwrap()));
    let normals: Vec<Direction> = (0..26)
        .map(|k| {
            // A spiral of 26 normals over the sphere (both poles included).
            let z = 1.0 - 2.0 * k as f64 / 25.0;
            let phi = k as f64 * 2.399_963;
            let s = (1.0 - z * z).max(0.0).sqrt();
            Direction::new(s * phi.cos(), s * phi.sin(), z)
        })
        .collect();
    for (name, scene) in cases {
        let (w, h) = (128, 64);
        let ctx = Context::new(panorama_scene(&scene, w)).unwrap();
        let pixels = cpu_panorama(&ctx, &CANCEL).unwrap();
        let sky = SkyLight::from_panorama(w, h, &pixels);
        // ‖L‖² on the panorama, less the energy of the nine coefficients: ‖L − L₂‖².
        let mut norm2 = Spectrum::ZERO;
        for j in 0..h {
            let omega = skyscatter::lighting::equirect_pixel_solid_angle(j, w, h);
            for i in 0..w {
                let p = pixels[(j * w + i) as usize];
                norm2 += Spectrum::new(p[0] as f64, p[1] as f64, p[2] as f64).powf(2.0) * omega;
            }
        }
        let residual = (norm2 - sky.sh.coefficients.iter().map(|c| *c * *c).sum::<Spectrum>()).max(Spectrum::ZERO);
        let bound = residual.powf(0.5) * COSINE_LOBE_TRUNCATION_NORM;
        let mean = sky.sh.coefficients[0] * (PI / (4.0 * PI).sqrt());
        let mut worst = 0.0f64;
        for &n in &normals {
            let exact = quadrature_irradiance(w, h, &pixels, n);
            let from_sh = sky.sh.irradiance(n);
            for c in 0..3 {
                let err = (from_sh[c] - exact[c]).abs();
                worst = worst.max(err / mean[c].max(1e-300));
                assert!(
                    err <= bound[c] + 5e-3 * mean[c],
                    "{name}: n {n:?} channel {c}: SH {} vs {} (bound {})",
                    from_sh[c],
                    exact[c],
                    bound[c]
                );
            }
        }
        eprintln!(
            "{name}: worst |E_SH − E| = {:.2} % of the mean irradiance; bound {:.2} %",
            100.0 * worst,
            100.0 * (bound / mean).max_element()
        );
    }
}

/// SH coefficients are linear in the radiance: the projection of a rotated copy of a sky is the
/// same sky's projection evaluated in the rotated frame, which checks the basis' order and signs
/// (a swapped pair or a flipped sign breaks it for some rotation).
#[test]
fn the_basis_order_follows_the_axes() {
    let lobe = |axis: Direction| {
        let mut samples = Vec::new();
        let n = 64;
        for i in 0..n {
            let z = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            for j in 0..2 * n {
                let phi = PI * (j as f64 + 0.5) / n as f64;
                let s = (1.0 - z * z).sqrt();
                let d = Direction::new(s * phi.cos(), s * phi.sin(), z);
                samples.push((d, Spectrum::splat(d.dot(axis).max(0.0).powi(4)), 4.0 * PI / (2 * n * n) as f64));
            }
        }
        ShRadiance::project(samples)
    };
    for axis in [Direction::X, Direction::Y, Direction::Z, Direction::new(1.0, -2.0, 0.5).normalize()] {
        let sh = lobe(axis);
        // The l ≤ 2 part of a lobe about `axis` peaks along it and is least opposite it.
        assert!(sh.radiance(axis).x > sh.radiance(-axis).x);
        let peak = sh.radiance(axis).x;
        for other in [Direction::X, Direction::Y, Direction::Z, -Direction::X, -Direction::Y, -Direction::Z] {
            if other.dot(axis) < 0.99 {
                assert!(sh.radiance(other).x < peak, "axis {axis:?}: {other:?}");
            }
        }
        // Zonal about the axis: the irradiance at 90° from it is the same all round.
        let u = skyscatter::geometry::orthonormal_basis(axis);
        let (a, b) = (sh.irradiance(u.0).x, sh.irradiance(u.1).x);
        assert!((a - b).abs() < 1e-3 * a.abs().max(1e-3), "axis {axis:?}: {a} vs {b}");
    }
}
