//! Lights that are lit bodies: an airless body (the Moon) sends back part of the sunlight it
//! receives, and that light lights another body's sky and ground as a faint sun would. The
//! scene's lights are its suns and every such body whose light at the observer is above
//! `render.light_threshold` of the brightest light's (`scene_lights`).
//!
//! The body's light at a distant viewer is its disc integral (the reflectance law integrated
//! over the lit, visible part of the sphere), per unit irradiance at the body:
//!
//! ```text
//!   lunar:    (R/d)² (w/4) D(α) P(α)(1 + B(α))          (`reflectance::lunar_disc_brightness`)
//!   Lambert:  (R/d)² (2a/3) [sin α + (π − α) cos α]/π   (geometric albedo 2a/3, Lambert's phase law)
//! ```
//!
//! with α the phase angle (sun–body–viewer) and the sunlight at the body filtered through every
//! other body on its way (a Moon in Earth's shadow lights little). The light leaves from the
//! body's centre (`LightSource::position`), is not blocked by its own body
//! (`LightSource::emitter`) and has no disc: the body is drawn as a surface. Its irradiance is
//! its value at the observer, used unchanged elsewhere as a nearby sun's is: across the Earth's
//! air the Moon's distance changes by 1.7 % at most (3.4 % in irradiance).

use crate::bodies::filter_light_through_atmospheres;
use crate::reflectance::{lunar_disc_brightness, Reflectance};
use crate::scattering::LightSource;
use crate::scene::{Body, Scene};
use crate::solar_disc::LimbDarkening;
use crate::units::{Number, Spectrum, PI};

/// The scene's lights: its suns (`Scene::resolved_suns`), then the lit bodies whose light at
/// the observer is above `render.light_threshold` of the brightest light's irradiance (its
/// largest channel).
pub fn scene_lights(scene: &Scene) -> Vec<LightSource> {
    let suns: Vec<LightSource> =
        scene.resolved_suns().iter().map(|s| LightSource::from_resolved(s, scene.wavelengths_nm)).collect();
    let observer = scene.observer_position();
    let mut lights = suns.clone();
    for (i, body) in scene.bodies.iter().enumerate() {
        if body.atmosphere.is_some() {
            continue;
        }
        let to_body = body.centre_m - observer;
        let d = to_body.length();
        if d <= body.radius_m {
            continue;
        }
        let direction = to_body / d;
        let mut irradiance = Spectrum::ZERO;
        for sun in &suns {
            let omega_s = sun.direction_from(body.centre_m);
            let alpha = omega_s.dot(-direction).clamp(-1.0, 1.0).acos();
            let filtered = filter_light_through_atmospheres(&scene.bodies, &[], body.centre_m, omega_s, sun, Some(i));
            irradiance += sun.irradiance * filtered * disc_brightness(body, alpha, body.radius_m / d);
        }
        lights.push(LightSource {
            direction,
            angular_radius: (body.radius_m / d).asin(),
            irradiance,
            position: Some(body.centre_m),
            limb_darkening: LimbDarkening::UNIFORM,
            emitter: Some(i),
        });
    }
    let brightest = lights.iter().map(|l| l.irradiance.max_element()).fold(0.0, f64::max);
    let threshold = scene.render.light_threshold * brightest;
    lights.retain(|l| l.emitter.is_none() || l.irradiance.max_element() > threshold);
    lights
}

/// The irradiance a body of the scene sends to a viewer at distance d in the direction of
/// phase angle `alpha`, per unit irradiance at the body (module docs), per channel.
pub fn disc_brightness(body: &Body, alpha: Number, radius_over_distance: Number) -> Spectrum {
    let a = body.albedo;
    match body.reflectance {
        Reflectance::Lunar => Spectrum::new(
            lunar_disc_brightness(a.x, alpha, radius_over_distance),
            lunar_disc_brightness(a.y, alpha, radius_over_distance),
            lunar_disc_brightness(a.z, alpha, radius_over_distance),
        ),
        Reflectance::Lambert => {
            let phase = (alpha.sin() + (PI - alpha) * alpha.cos()) / PI;
            a * (radius_over_distance.powi(2) * 2.0 / 3.0 * phase)
        }
    }
}
