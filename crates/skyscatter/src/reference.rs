//! The reference mode: a converged solution of the radiative transfer equation in full spherical
//! geometry, for any scene the renderer draws (several bodies, eclipses, other planets).
//!
//! The radiance along a ray splits into a deterministic part and a Monte Carlo part:
//!
//! ```text
//!   L = L_1  +  L_≥2,
//! ```
//!
//! where L_1 is the single-scattered sunlight along the ray plus the direct sun on the surface it
//! reaches, both from the ordinary march (`Context::in_scattering` with no multiple-scattering
//! term). L_≥2, every path with two or more scattering or reflection events, is estimated by a
//! volumetric path tracer with next-event estimation toward each sun: free flights by delta
//! tracking against a per-channel majorant, scattering directions sampled exactly from the phase
//! functions, Lambertian bounces on every body, and Russian roulette after a few events. The first
//! vertex of each path skips its sun connection because L_1 already counts it; in expectation
//! the two halves add up to the whole solution, with no discretisation of angles or heights.
//!
//! Deterministic for fixed inputs: every ray's random stream is seeded from a hash of the ray and
//! the channel. The number of paths per ray and channel grows in batches until the standard error
//! of L_≥2 falls below `tolerance` × L (or the cap is reached), which is how "converged" is made
//! concrete: at the default 1e-3 the noise is an order of magnitude below the accuracy bounds.
//! The standard error is only trusted once `min_nonzero` paths have carried light: a run of
//! paths that all found none has a sample variance of 0 whether the true value is 0 or merely
//! rare, and a rule that accepted it would stop exactly where light is hardest to find (deep
//! twilight, where only paths reaching the sunlit air high above contribute: at a sun 9° below
//! the horizon such a rule returned 0 or 4.6·10⁻⁷ at 550 nm depending on a 1 m shift of the
//! origin). A ray whose light stays that rare runs to `max_paths` and says so (`converged`).

use crate::geometry::orthonormal_basis;
use crate::phase::PhaseFunction;
use crate::scattering::Context;
use crate::units::{Direction, Position, Spectrum, PI};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// How many paths the reference mode traces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Paths per batch (per ray and channel).
    pub batch: u32,
    /// At least this many paths.
    pub min_paths: u32,
    /// At most this many paths.
    pub max_paths: u32,
    /// Target standard error of the Monte Carlo part, relative to the total radiance.
    pub tolerance: f64,
    /// Paths with a non-zero contribution needed before the standard error is trusted.
    pub min_nonzero: u32,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self { batch: 512, min_paths: 2048, max_paths: 1 << 18, tolerance: 1e-3, min_nonzero: 256 }
    }
}

impl ReferenceSettings {
    /// A cheaper budget for pictures: each pixel is one sample of a smooth field, so a few
    /// hundred paths give a clean image.
    pub fn for_pictures() -> Self {
        Self { batch: 64, min_paths: 64, max_paths: 1024, tolerance: 1e-2, min_nonzero: 32 }
    }
}

/// Events after which Russian roulette starts, and the hard cap on a path's length.
const ROULETTE_AFTER: u32 = 4;
const MAX_EVENTS: u32 = 256;

/// One channel's estimate: mean and standard error of L_≥2, and the paths traced.
#[derive(Clone, Copy, Debug, Default)]
pub struct Estimate {
    pub mean: f64,
    pub standard_error: f64,
    pub paths: u32,
    /// Whether the stopping rule was met (else `max_paths` ran out first).
    pub converged: bool,
}

impl Context {
    /// L_≥2 along the ray, per channel, to the tolerance of `settings` relative to `total_hint`
    /// (the deterministic part, used to judge convergence).
    pub fn multiple_scattering_reference(
        &self,
        origin: Position,
        dir: Direction,
        total_hint: Spectrum,
        settings: &ReferenceSettings,
    ) -> [Estimate; 3] {
        let mut out = [Estimate::default(); 3];
        for (c, estimate) in out.iter_mut().enumerate() {
            let mut rng = Pcg64Mcg::seed_from_u64(ray_seed(origin, dir, c as u64));
            let (mut sum, mut sum2, mut n, mut nonzero) = (0.0f64, 0.0f64, 0u32, 0u32);
            loop {
                for _ in 0..settings.batch {
                    let v = self.trace_path(origin, dir, c, &mut rng);
                    sum += v;
                    sum2 += v * v;
                    nonzero += u32::from(v != 0.0);
                }
                n += settings.batch;
                let mean = sum / n as f64;
                let var = (sum2 / n as f64 - mean * mean).max(0.0);
                let se = (var / n as f64).sqrt();
                let total = total_hint[c] + mean;
                let converged = n >= settings.min_paths
                    && nonzero >= settings.min_nonzero
                    && se <= settings.tolerance * total.abs().max(1e-30);
                *estimate = Estimate { mean, standard_error: se, paths: n, converged };
                if converged || n >= settings.max_paths {
                    break;
                }
            }
        }
        out
    }

    /// The once-scattered (or once-reflected) sunlight arriving at `origin` along −`dir`: the
    /// march's single scattering over every atmosphere the ray crosses and the direct sun on the
    /// surface it reaches, in channel `c`.
    fn single_scattered(&self, origin: Position, dir: Direction, c: usize) -> f64 {
        let (hit, segments) = self.ray_path(origin, dir);
        let (mut radiance, mut transmittance) = (0.0, 1.0);
        for (t0, t1, i) in segments {
            let steps = self.scene.render.view_steps as usize;
            let (l, t) = self.in_scattering(i, origin + dir * t0, dir, t1 - t0, &self.lights, steps);
            radiance += transmittance * l[c];
            transmittance *= t[c];
        }
        if let Some((t, i)) = hit {
            radiance += transmittance * self.surface_radiance(i, origin + dir * t, -dir)[c];
        }
        radiance
    }

    /// One path's contribution to L_≥2 in channel `c`.
    ///
    /// A vertex in a body's shadow gathers the next vertex's sunlight by a march rather than by
    /// that vertex's connection to the sun: after its scattering direction is sampled, the
    /// once-scattered light arriving along that direction (`single_scattered`) is added, and the
    /// next vertex's sun connection, which the march already integrates, is skipped. Which of the
    /// two counts the next vertex is decided at this vertex, before the next is sampled, so the
    /// estimator is unbiased either way. Sunlit vertices keep the cheap connection (daylight
    /// costs what it did); shadowed ones march, which in twilight is the difference between
    /// converging and not: a vertex low in the Earth's shadow finds light only in the sunlit air
    /// high above, which a sampled next vertex rarely reaches and the march crosses every time.
    fn trace_path(&self, origin: Position, dir: Direction, c: usize, rng: &mut Pcg64Mcg) -> f64 {
        let mut pos = origin;
        let mut dir = dir;
        let mut throughput = 1.0;
        let mut radiance = 0.0;
        // Whether the previous vertex gathered the next one's sunlight by a march.
        let mut marched = false;
        for event in 0..MAX_EVENTS {
            // Vertex 0's sun connection is L_1; a vertex after a march was counted by it.
            let connect = event > 0 && !marched;
            match self.free_flight(pos, dir, c, rng) {
                Flight::Escaped => break,
                Flight::Collision { point, body } => {
                    let atmosphere = self.scene.bodies[body].atmosphere.as_ref().expect("collision in an atmosphere");
                    let altitude = (point - self.scene.bodies[body].centre_m).length() - atmosphere.bottom_radius;
                    let thickness = atmosphere.thickness();
                    // σ_s,k per constituent at this point, channel c.
                    let mut sigma_s = [0.0; crate::multiple_scattering::MAX_CONSTITUENTS];
                    let (mut total_s, mut total_t) = (0.0, 0.0);
                    for (k, constituent) in atmosphere.constituents.iter().enumerate() {
                        let rho = constituent.density.density(altitude, thickness);
                        sigma_s[k] = crate::atmosphere::Atmosphere::constituent_scattering(constituent)[c] * rho;
                        total_s += sigma_s[k];
                        total_t += sigma_s[k] + constituent.absorption[c] * rho;
                    }
                    // Where nothing scatters (a pure absorber such as ozone alone) the path ends
                    // here: its weight is 0, and the phase mixture below would be 0/0.
                    if total_t <= 0.0 || total_s <= 0.0 {
                        break;
                    }
                    throughput *= total_s / total_t;
                    let mut sunlit = false;
                    {
                        for light in &self.lights {
                            let omega_s = light.direction_from(point);
                            let t = crate::bodies::filter_light_through_atmospheres(
                                &self.scene.bodies,
                                &self.tables,
                                point,
                                omega_s,
                                light,
                                None,
                            )[c];
                            sunlit |= t > 0.0;
                            if connect && t > 0.0 {
                                let nu = dir.dot(omega_s);
                                let p: f64 = atmosphere
                                    .constituents
                                    .iter()
                                    .zip(&sigma_s)
                                    .map(|(k, s)| s * k.phase.evaluate(nu)[c])
                                    .sum::<f64>()
                                    / total_s;
                                radiance += throughput * light.irradiance[c] * t * p;
                            }
                        }
                    }
                    // Choose the constituent that scatters, then sample its phase function.
                    let mut u = rng.random::<f64>() * total_s;
                    let mut chosen = 0;
                    for (k, s) in sigma_s.iter().enumerate().take(atmosphere.constituents.len()) {
                        chosen = k;
                        if u < *s {
                            break;
                        }
                        u -= s;
                    }
                    dir = sample_phase(&atmosphere.constituents[chosen].phase, c, dir, rng);
                    pos = point;
                    marched = !sunlit;
                    if marched {
                        radiance += throughput * self.single_scattered(pos, dir, c);
                    }
                }
                Flight::Surface { point, body } => {
                    let b = &self.scene.bodies[body];
                    let n = (point - b.centre_m).normalize();
                    let lifted = b.centre_m + n * (b.radius_m + 1e-3);
                    let albedo = b.albedo[c];
                    if albedo <= 0.0 {
                        break;
                    }
                    let mut sunlit = false;
                    {
                        for light in &self.lights {
                            let omega_s = light.direction_from(lifted);
                            let cos = n.dot(omega_s);
                            if cos > 0.0 {
                                let t = crate::bodies::filter_light_through_atmospheres(
                                    &self.scene.bodies,
                                    &self.tables,
                                    lifted,
                                    omega_s,
                                    light,
                                    None,
                                )[c];
                                sunlit |= t > 0.0;
                                if connect {
                                    radiance += throughput * albedo / PI * light.irradiance[c] * t * cos;
                                }
                            }
                        }
                    }
                    throughput *= albedo;
                    dir = sample_cosine(n, rng);
                    pos = lifted;
                    marched = !sunlit;
                    if marched {
                        radiance += throughput * self.single_scattered(pos, dir, c);
                    }
                }
            }
            if event >= ROULETTE_AFTER {
                let survive = throughput.min(0.95);
                if rng.random::<f64>() >= survive {
                    break;
                }
                throughput /= survive;
            }
        }
        radiance
    }

    /// Delta tracking from `pos` along `dir` in channel `c` through every atmosphere, up to the
    /// first solid body.
    fn free_flight(&self, pos: Position, dir: Direction, c: usize, rng: &mut Pcg64Mcg) -> Flight {
        let bodies = &self.scene.bodies;
        let (hit, segments) = self.ray_path(pos, dir);
        for (t0, t1, i) in segments {
            let b = &bodies[i];
            let a = b.atmosphere.as_ref().expect("segment has an atmosphere");
            // Every profile is ≤ 1, so the sum of the coefficients bounds σ_t everywhere.
            let majorant: f64 = a
                .constituents
                .iter()
                .map(|k| crate::atmosphere::Atmosphere::constituent_scattering(k)[c] + k.absorption[c])
                .sum();
            if majorant <= 0.0 {
                continue;
            }
            let mut t = t0;
            loop {
                t -= (1.0 - rng.random::<f64>()).ln() / majorant;
                if t >= t1 {
                    break;
                }
                let p = pos + dir * t;
                let altitude = (p - b.centre_m).length() - a.bottom_radius;
                let sigma_t = a.extinction(altitude)[c];
                if rng.random::<f64>() * majorant < sigma_t {
                    return Flight::Collision { point: p, body: i };
                }
            }
        }
        match hit {
            Some((t, body)) => Flight::Surface { point: pos + dir * t, body },
            None => Flight::Escaped,
        }
    }
}

enum Flight {
    Escaped,
    Collision { point: Position, body: usize },
    Surface { point: Position, body: usize },
}

/// A 64-bit hash of the ray and channel (splitmix64 over the coordinates' bits), so each ray has
/// its own reproducible random stream.
fn ray_seed(origin: Position, dir: Direction, channel: u64) -> u64 {
    let mut h = 0x9e37_79b9_7f4a_7c15u64 ^ channel;
    for v in [origin.x, origin.y, origin.z, dir.x, dir.y, dir.z] {
        h ^= v.to_bits();
        h = h.wrapping_add(0x9e37_79b9_7f4a_7c15);
        h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        h ^= h >> 31;
    }
    h
}

/// A direction about `axis` with polar cosine `cos_theta` and a uniform azimuth.
fn around(axis: Direction, cos_theta: f64, rng: &mut Pcg64Mcg) -> Direction {
    let (t, b) = orthonormal_basis(axis);
    let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
    let phi = 2.0 * PI * rng.random::<f64>();
    (axis * cos_theta + (t * phi.cos() + b * phi.sin()) * sin_theta).normalize()
}

/// Henyey–Greenstein sampling by inversion of its CDF (pbrt-v4 `SampleHenyeyGreenstein`).
fn sample_henyey_greenstein_cos(g: f64, u: f64) -> f64 {
    if g.abs() < 1e-3 {
        return 1.0 - 2.0 * u;
    }
    let s = (1.0 - g * g) / (1.0 + g - 2.0 * g * u);
    ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
}

/// Sample a new direction from `phase` (channel `c`) about the current direction `dir`.
/// Rayleigh and Cornette–Shanks by rejection: against uniform (bound 3/2) and against HG with
/// the same g (bound 3/(2 + g²) ≤ 3/2), exact for any g.
fn sample_phase(phase: &PhaseFunction, c: usize, dir: Direction, rng: &mut Pcg64Mcg) -> Direction {
    let cos_theta = match phase {
        PhaseFunction::Isotropic => 1.0 - 2.0 * rng.random::<f64>(),
        PhaseFunction::Rayleigh => loop {
            let mu = 1.0 - 2.0 * rng.random::<f64>();
            if rng.random::<f64>() * 2.0 <= 1.0 + mu * mu {
                break mu;
            }
        },
        PhaseFunction::HenyeyGreenstein { g } => sample_henyey_greenstein_cos(g[c], rng.random()),
        PhaseFunction::CornetteShanks { g } => loop {
            let mu = sample_henyey_greenstein_cos(g[c], rng.random());
            if rng.random::<f64>() * 2.0 <= 1.0 + mu * mu {
                break mu;
            }
        },
    };
    around(dir, cos_theta, rng)
}

/// Cosine-weighted hemisphere about `n` (Lambertian reflection sampled exactly, weight = albedo).
fn sample_cosine(n: Direction, rng: &mut Pcg64Mcg) -> Direction {
    let cos_theta = rng.random::<f64>().sqrt();
    around(n, cos_theta, rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sampled cosines must follow the evaluated phase function: compare histograms of
    /// 400 000 samples in 20 bins with the integral of P over each bin.
    #[test]
    fn sampled_directions_follow_the_phase_functions() {
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        for phase in [
            PhaseFunction::Rayleigh,
            PhaseFunction::HenyeyGreenstein { g: Spectrum::splat(0.8) },
            PhaseFunction::HenyeyGreenstein { g: Spectrum::splat(-0.3) },
            PhaseFunction::CornetteShanks { g: Spectrum::splat(0.7) },
        ] {
            let n = 400_000;
            let bins = 20;
            let mut hist = vec![0usize; bins];
            for _ in 0..n {
                let d = sample_phase(&phase, 0, Direction::Z, &mut rng);
                hist[(((d.z + 1.0) / 2.0 * bins as f64) as usize).min(bins - 1)] += 1;
            }
            for (b, count) in hist.iter().enumerate() {
                let (m0, m1) = (-1.0 + 2.0 * b as f64 / bins as f64, -1.0 + 2.0 * (b + 1) as f64 / bins as f64);
                let steps = 200;
                let expected: f64 = (0..steps)
                    .map(|i| {
                        let mu = m0 + (i as f64 + 0.5) * (m1 - m0) / steps as f64;
                        2.0 * PI * phase.evaluate(mu).x * (m1 - m0) / steps as f64
                    })
                    .sum();
                let observed = *count as f64 / n as f64;
                // 5 standard deviations of a binomial count, plus 1e-4 for the bin quadrature.
                let sigma = (expected * (1.0 - expected) / n as f64).sqrt();
                assert!(
                    (observed - expected).abs() < 5.0 * sigma + 1e-4,
                    "{phase:?} bin {b}: {observed} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn cosine_sampling_has_mean_cosine_two_thirds() {
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let n = 200_000;
        let mean: f64 = (0..n).map(|_| sample_cosine(Direction::Z, &mut rng).z).sum::<f64>() / n as f64;
        // ∫cos·(cos/π) dω = 2/3; standard error 0.24/√n = 5e-4.
        assert!((mean - 2.0 / 3.0).abs() < 3e-3, "{mean}");
    }
}
