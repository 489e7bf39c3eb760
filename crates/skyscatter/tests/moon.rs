//! The Moon's light, rendered: the lunar law (`reflectance.rs`) through the renderer's own
//! surface shading, against its closed-form disc integral and the measured phase curve.

use skyscatter::ephemeris::MOON_RADIUS_M;
use skyscatter::reflectance::{lunar_disc_brightness, LUNAR_SINGLE_SCATTERING_ALBEDO_V};
use skyscatter::units::{Direction, Position, Spectrum};
use skyscatter::{presets, Context, Scene};

const MEAN_DISTANCE_M: f64 = 384_400e3;

/// The `full-moon` preset's Moon alone at the origin, grey (w = the V fit), lit by a unit sun
/// from phase angle `alpha` as seen from +z at the mean distance.
fn moon_at_phase(alpha_deg: f64) -> Context {
    let mut scene: Scene = presets::scene("full-moon").unwrap();
    let mut moon = scene.bodies.iter().find(|b| b.name == "moon").unwrap().clone();
    moon.centre_m = Position::ZERO;
    moon.albedo = Spectrum::splat(LUNAR_SINGLE_SCATTERING_ALBEDO_V);
    scene.bodies = vec![moon];
    let a = alpha_deg.to_radians();
    let sun = &mut scene.suns[0];
    sun.direction = Some(Direction::new(a.sin(), 0.0, a.cos()));
    sun.irradiance = Spectrum::ONE;
    scene.camera.position_m = Some(Position::new(0.0, 0.0, MEAN_DISTANCE_M));
    scene.camera.look_at_m = Some(Position::ZERO);
    Context::new(scene).unwrap()
}

/// The irradiance at the camera from the Moon, Σ L dΩ over a tangent-plane grid around the
/// Moon's direction (dΩ = du dv/(1 + u² + v²)^{3/2}), and the radiance at the disc's centre
/// and at 90 % of its radius along y (across the line to the sun, both on the lit side at
/// full Moon).
fn rendered(ctx: &Context, n: usize) -> (f64, f64, f64) {
    let eye = Position::new(0.0, 0.0, MEAN_DISTANCE_M);
    let half = 1.02 * MOON_RADIUS_M / MEAN_DISTANCE_M;
    let du = 2.0 * half / n as f64;
    let mut e = 0.0;
    for j in 0..n {
        for i in 0..n {
            let (u, v) = (-half + (i as f64 + 0.5) * du, -half + (j as f64 + 0.5) * du);
            let dir = Direction::new(u, v, -1.0).normalize();
            e += ctx.radiance(eye, dir).diffuse.y * du * du / (1.0 + u * u + v * v).powf(1.5);
        }
    }
    let at = |v: f64| ctx.radiance(eye, Direction::new(0.0, v, -1.0).normalize()).diffuse.y;
    (e, at(0.0), at(0.9 * MOON_RADIUS_M / MEAN_DISTANCE_M))
}

#[test]
fn the_rendered_moon_is_its_disc_integral_and_follows_the_phase_curve() {
    let k = MOON_RADIUS_M / MEAN_DISTANCE_M;
    for alpha_deg in [5.0, 30.0, 60.0, 90.0, 120.0] {
        let (e, _, _) = rendered(&moon_at_phase(alpha_deg), 240);
        let closed = lunar_disc_brightness(LUNAR_SINGLE_SCATTERING_ALBEDO_V, alpha_deg.to_radians(), k);
        eprintln!("α {alpha_deg}°: rendered/disc integral {:.5}", e / closed);
        // 240 × 240 samples across the disc (partial coverage at the limb and the terminator:
        // −1.6 % at 120° with 160, −1.0 % with 480), a viewer 221 radii away rather than at
        // infinity (phase angles ±0.26° across the disc: +0.4 % at 5°): 2 %.
        assert!((e / closed - 1.0).abs() < 0.02, "α {alpha_deg}°: rendered {e:e}, disc integral {closed:e}");
        // The measured phase curve (Krisciunas & Schaefer 1991), V against the Sun's −26.74, 10 %.
        if alpha_deg >= 10.0 {
            let law = 10f64.powf(-0.4 * (-12.73 + 0.026 * alpha_deg + 4e-9 * alpha_deg.powi(4) + 26.74));
            assert!((e / law - 1.0).abs() < 0.10, "α {alpha_deg}°: {e:e} against the phase law's {law:e}");
        }
    }
    // In sunlight of 127 klx (V = −26.74) the full Moon of α = 5° gives the observed 0.25–0.3 lx.
    let full = rendered(&moon_at_phase(5.0), 240).0 * 127e3;
    assert!((0.25..0.33).contains(&full), "{full} lx");
}

#[test]
fn the_full_moon_is_flat_to_its_limb() {
    // Lommel–Seeliger's μ₀/(μ₀ + μ) at full phase is ½ everywhere: the full Moon has no limb
    // darkening (Lambert's would fall to cos 64° = 0.44 at 90 % of the radius). At 2° of phase
    // the point at 90 % sees the sun 2° off, and the surge is the same to 0.1 %: 2 %.
    let (_, centre, limb) = rendered(&moon_at_phase(2.0), 2);
    assert!((limb / centre - 1.0).abs() < 0.02, "limb/centre {}", limb / centre);
}
