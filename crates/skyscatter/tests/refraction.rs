//! Refraction in whole scenes: when the air near an observer stops being sunlit, and where the
//! setting sun is drawn.

use skyscatter::bodies::body_light_transmittance;
use skyscatter::units::{Direction, Position, Spectrum, DEG, KM};
use skyscatter::{presets, Context, Scene};

fn earth(sun_elevation_deg: f64) -> Context {
    let mut scene: Scene = presets::scene("earth").unwrap();
    scene.suns[0].elevation_deg = sun_elevation_deg;
    scene.suns[0].azimuth_deg = 90.0;
    Context::new(scene).unwrap()
}

/// Sunlight reaching the point at `altitude` above the observer's ground point.
fn sunlight_at(ctx: &Context, altitude: f64) -> Spectrum {
    let body = &ctx.scene.bodies[0];
    let light = &ctx.lights[0];
    let x = body.centre_m + Position::Z * (body.radius_m + altitude);
    body_light_transmittance(body, None, x, light.direction, light.angular_radius, &light.limb_darkening)
}

#[test]
fn air_near_the_observer_goes_dark_when_the_upper_limb_sets() {
    // The sun's centre sets for the air at altitude h when its geometric depression passes that
    // of the ray grazing the ground (0.59° at 0 m, 1.72° at 1 km for the preset's air, checked
    // against an independent ray trace in `refraction.rs`); the upper limb, 0.267° higher, a
    // little later. The writeup's displacement kept both lit to 2.4° and 2.8°.
    for (h, limit_deg) in [(0.0, 0.589), (1.0 * KM, 1.722)] {
        let lit = sunlight_at(&earth(-(limit_deg - 0.1)), h);
        let half = sunlight_at(&earth(-limit_deg), h);
        let set = sunlight_at(&earth(-(limit_deg + 0.267 + 0.01)), h);
        let old_limit = sunlight_at(&earth(if h < 10.0 { -2.4 } else { -2.77 }), h);
        println!("h {h} m: {lit:?} {half:?} {set:?}");
        assert!(lit.x > 0.0 && half.x > 0.0 && half.x < lit.x, "h {h}: {lit:?} {half:?}");
        assert_eq!(set, Spectrum::ZERO, "h {h}: lit after the upper limb set");
        assert_eq!(old_limit, Spectrum::ZERO);
    }
}

#[test]
fn sunlight_fades_continuously_through_sunset() {
    // Step the sun through the refracted horizon by 0.005°: the light on the ground falls
    // smoothly, the disc sinking strip by strip. A jump shows as a step several times larger
    // than both its neighbours; each channel is checked in its own scale.
    let ctx = earth(0.0);
    let body = &ctx.scene.bodies[0];
    let light = &ctx.lights[0];
    let x = body.centre_m + Position::Z * (body.radius_m + 2.0);
    let at = |e_deg: f64| {
        let e = e_deg * DEG;
        let omega = Direction::new(e.cos(), 0.0, e.sin());
        body_light_transmittance(body, None, x, omega, light.angular_radius, &light.limb_darkening)
    };
    let t: Vec<Spectrum> = (0..=600).map(|i| at(2.0 - 0.005 * i as f64)).collect();
    for c in 0..3 {
        let steps: Vec<f64> = t.windows(2).map(|w| w[0][c] - w[1][c]).collect();
        for (i, s) in steps.iter().enumerate() {
            assert!(*s >= -1e-6 * t[i][c], "channel {c}, step {i}: brighter as the sun sinks: {s}");
            let neighbours = steps[i.saturating_sub(1)].max(steps[(i + 1).min(steps.len() - 1)]);
            assert!(
                *s <= 3.0 * neighbours + 1e-12 * t[0][c],
                "channel {c}, step {i} ({}°): jump {s} against {neighbours}",
                2.0 - 0.005 * i as f64
            );
        }
    }
    assert!(t[0].min_element() > 0.0);
    assert_eq!(*t.last().unwrap(), Spectrum::ZERO);
}

#[test]
fn the_setting_sun_is_drawn_at_its_refracted_flattened_position() {
    // The sun's centre 0.3° below the geometric horizon: drawn above it, raised by the horizon
    // refraction (~0.5°), and squeezed vertically: the lower limb is raised more than the upper.
    let ctx = earth(-0.3);
    let o = ctx.scene.observer_position();
    let seen = |elevation_deg: f64, azimuth_offset_deg: f64| {
        let (e, a) = (elevation_deg * DEG, (90.0 + azimuth_offset_deg) * DEG);
        let dir = Direction::new(a.sin() * e.cos(), a.cos() * e.cos(), e.sin());
        ctx.sun_disc_radiance(o, dir).y > 0.0
    };
    // Vertical extent at the disc's azimuth, and horizontal extent through its middle.
    let elevations: Vec<f64> = (0..2000).map(|i| -1.0 + i as f64 * 0.001).filter(|&e| seen(e, 0.0)).collect();
    let (bottom, top) = (elevations[0], *elevations.last().unwrap());
    let middle = 0.5 * (bottom + top);
    let widths: Vec<f64> = (0..2000).map(|i| -0.5 + i as f64 * 0.0005).filter(|&a| seen(middle, a)).collect();
    let width = widths.last().unwrap() - widths[0];
    let height = top - bottom;
    println!("disc from {bottom:.3}° to {top:.3}°, height {height:.3}°, width {width:.3}°");
    assert!(bottom > -0.05, "the lower limb at {bottom}° should show above the horizon");
    assert!((width - 0.5334).abs() < 0.005, "horizontal diameter {width}° (azimuths are not bent)");
    assert!(height < 0.9 * width && height > 0.6 * width, "height {height}° of width {width}°: not flattened");
}

#[test]
fn the_linearised_disc_matches_the_exact_one() {
    // The sky-view path draws the disc linearised about its apparent centre (`ApparentDisc`); the
    // march bends every pixel's ray by the table. Over a fine grid round the disc the two must
    // give the same light, centre and height. Tolerances: 0.5 % of the disc's light and 0.005°
    // (0.3′, about 2 % of its radius) for the centre and the height; the grid step is 0.002°, and
    // the curvature of δ over the disc at the horizon is a few arcseconds.
    use skyscatter::refraction::ApparentDisc;
    for altitude_m in [2.0, 10_000.0] {
        for sun_deg in [45.0, 10.0, 2.0, 0.5, 0.0, -0.3, -0.5] {
            let mut scene: Scene = presets::scene("earth").unwrap();
            scene.suns[0].elevation_deg = sun_deg;
            scene.suns[0].azimuth_deg = 90.0;
            scene.observer.altitude_m = altitude_m;
            let ctx = Context::new(scene).unwrap();
            let body = &ctx.scene.bodies[0];
            let o = ctx.scene.observer_position();
            let light = &ctx.lights[0];
            let table = body.atmosphere.as_ref().unwrap().refraction_table();
            let disc = ApparentDisc::seen_from(
                table,
                o - body.centre_m,
                light.direction,
                light.angular_radius,
                light.disc_radiance(),
                &light.limb_darkening,
            );
            let centre_deg = disc.centre.z.asin() / DEG;
            // Per disc: (light, light-weighted elevation, lowest and highest lit elevation).
            let mut sums = [[0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY]; 2];
            let step = 0.002;
            for i in 0..=600 {
                let e_deg = centre_deg - 0.6 + i as f64 * step;
                // Rays below the horizon meet the ground: neither path draws a disc there.
                let e = e_deg * DEG;
                for j in 0..=300 {
                    let a = (90.0 - 0.3 + j as f64 * step) * DEG;
                    let dir = Direction::new(a.sin() * e.cos(), a.cos() * e.cos(), e.sin());
                    let rel = o - body.centre_m;
                    if skyscatter::geometry::ray_hits_sphere(body.radius_m, rel.length(), dir.dot(rel.normalize())) {
                        continue;
                    }
                    for (k, l) in [ctx.sun_disc_radiance(o, dir), disc.radiance(dir)].into_iter().enumerate() {
                        let w = l.y * e.cos();
                        sums[k][0] += w;
                        sums[k][1] += w * e_deg;
                        if w > 0.0 {
                            sums[k][2] = sums[k][2].min(e_deg);
                            sums[k][3] = sums[k][3].max(e_deg);
                        }
                    }
                }
            }
            let [exact, linear] = sums;
            if sun_deg < -0.4 && altitude_m < 100.0 && exact[0] == 0.0 {
                assert_eq!(linear[0], 0.0, "sun {sun_deg}°: a set sun drawn");
                continue;
            }
            let ratio = linear[0] / exact[0];
            let (ce, cl) = (exact[1] / exact[0], linear[1] / linear[0]);
            let (he, hl) = (exact[3] - exact[2], linear[3] - linear[2]);
            println!(
                "{altitude_m} m, sun {sun_deg}°: light ratio {ratio:.5}, centre {ce:.4}° vs {cl:.4}°, height {he:.3}° vs {hl:.3}°"
            );
            assert!((ratio - 1.0).abs() < 5e-3, "{altitude_m} m, sun {sun_deg}°: light ratio {ratio}");
            assert!((ce - cl).abs() < 5e-3, "{altitude_m} m, sun {sun_deg}°: centre {ce}° vs {cl}°");
            assert!((he - hl).abs() < 5e-3 + step, "{altitude_m} m, sun {sun_deg}°: height {he}° vs {hl}°");
        }
    }
}
