//! Multiple scattering: the writeup's heuristic (Algorithm 3, `getApproximateMultipleScattering`)
//! and the physically based tables of the `lut` mode, laid out as Hillaire 2020 (§5.5) lays out
//! his: the light scattered two or more times, per unit sun irradiance, at each radius r and
//! sun zenith cosine μ_s (Ψ_ms, read at every step of a march as σ_s Ψ_ms), and the ground's sky
//! irradiance E_sky(μ_s).
//!
//! Hillaire fills Ψ_ms in one pass: the second order L_2nd, and every later one as the
//! geometric series L_2nd/(1 − f_ms), f_ms the share of isotropic light a point's neighbourhood
//! scatters back to it; the ground lit by the direct sun alone. Here the orders are summed one
//! by one instead (`ScatteringOrders`), each from where the one before put its light, with the
//! ground lit by each order's own irradiance (so every ground–sky return is in), and the
//! ground's reflected light kept with its dipole, which a forward phase function passes on
//! upward. Against the reference path tracer this takes the sky's irradiance at the ground from
//! 0.97–1.03 of the reference's (2–3 % low at a low sun, 2–3 % high in the red over a bright
//! ground) to 0.99–1.00, the twilight zenith from 0.90–0.99 to 0.97–1.07 between the horizon
//! and 6° below it, and keeps a white furnace at ten times Earth's air below 1 where the series
//! sent up 1.03 of what came in (`tests/lighting.rs`, `tests/twilight.rs`, `tests/energy.rs`).

use crate::atmosphere::{ApproximateMultipleScattering, Atmosphere, MediumSample};
use crate::density::normalised_height;
use crate::geometry::ray_sphere_intersections;
use crate::lut::{
    multiple_scattering_uv_from_r_mu_s, r_mu_from_transmittance_uv, r_mu_s_from_multiple_scattering_uv,
    ray_intersects_ground, transmittance_uv_from_r_mu, Table2, GROUND_IRRADIANCE_SIZE, MULTIPLE_SCATTERING_LUT_HEIGHT,
    MULTIPLE_SCATTERING_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT, TRANSMITTANCE_LUT_WIDTH,
};
use crate::phase::clip_forward_peak;
use crate::transmittance::{beer_lambert, optical_depth, LIGHT_PATH_SEGMENTS};
use crate::units::{Direction, Length, Number, Position, Spectrum, PI};

/// Directions over the sphere in the MS LUT integral: zenith bands uniform in μ (equal solid
/// angle) × azimuths over the half-circle [0, π] (the other half is its mirror image).
pub const MS_SPHERE_MU_SAMPLES: usize = 16;
pub const MS_SPHERE_PHI_SAMPLES: usize = 8;
/// The same for the third order on: their light is smoother (spread by two scatterings or
/// more), and half the azimuths give the same sky irradiance to 10⁻⁴ (a quarter of the
/// directions, 8 × 4, loses 0.3 %).
pub const HIGHER_ORDER_MU_SAMPLES: usize = 16;
pub const HIGHER_ORDER_PHI_SAMPLES: usize = 4;
/// Steps per ray in the LUT integrals. Hillaire's 20 uniform steps with sample offset 0.3
/// over-weight the dense lowest layers (its MS term near the ground comes out ~10 % high). The
/// same 20 steps crowded quadratically toward the densest point, each integrated exactly for
/// constant coefficients, agree with 40 to < 0.05 % in the sky radiance at the ground.
pub const MS_MARCH_STEPS: usize = 20;
/// Hemisphere samples for the ground's sky irradiance (zenith bands × azimuths over [0, π]).
pub const GROUND_IRRADIANCE_MU_SAMPLES: usize = 16;
pub const GROUND_IRRADIANCE_PHI_SAMPLES: usize = 12;

/// Isotropic phase function p_u = 1/(4π). units: sr⁻¹.
const P_U: f64 = 1.0 / (4.0 * PI);

/// The most constituents an atmosphere may have (scene validation enforces it).
pub const MAX_CONSTITUENTS: usize = 8;

/// The writeup's `getApproximateMultipleScattering` (Algorithm 3): a soft ambient glow added to
/// the in-scattering at one march step, per unit sun irradiance. units: m⁻¹ sr⁻¹.
///
/// 1–4. No glow where the step's scattering coefficient `sigma_s` is too low to scatter.
/// 5–8. No glow where too little sunlight reaches the step (`light_transmittance`).
/// 9.   A height weight (1 − h)^p, h normalised, favouring the lower atmosphere.
/// 10–12. gain · σ_s · p_u · weight · (1 − e^(−τ_s)) · (the transmitted sunlight, tinted toward
///      its colour), where τ_s is the shell's vertical scattering optical depth per channel. In an
///      optically thin atmosphere 1 − e^(−τ_s) ≈ τ_s, the share of light scattered once more,
///      which gives the term the strong colour dependence real multiple scattering has (∝ σ_s τ_s,
///      roughly λ⁻⁸ for air). The writeup grows with τ_s itself, without bound: at a hundred times
///      Earth's air the sky then sends up 1.2–3.6 times the light that comes in. Saturating at
///      the share of light scattered at all keeps the radiance this term adds along any ray below
///      gain · p_u times the transmitted sunlight, since ∫ T σ_s dt ≤ σ_s/σ_t ≤ 1
///      (white-furnace test, `tests/energy.rs`).
pub fn approximate_multiple_scattering(
    params: &ApproximateMultipleScattering,
    atmosphere: &Atmosphere,
    altitude: Length,
    sigma_s: Spectrum,
    light_transmittance: Spectrum,
) -> Spectrum {
    let density = sigma_s.element_sum() / 3.0;
    if density < params.min_scattering {
        return Spectrum::ZERO;
    }
    let light = light_transmittance.element_sum() / 3.0;
    if light < params.min_light_transmittance {
        return Spectrum::ZERO;
    }
    let h = normalised_height(altitude, atmosphere.thickness());
    let height_weight = (1.0 - h).powf(params.height_exponent);
    let tinted = Spectrum::splat(light).lerp(light_transmittance, params.light_tint);
    let scattered_share = Spectrum::ONE - beer_lambert(atmosphere.vertical_scattering_optical_depth());
    sigma_s * tinted * scattered_share * (params.gain * P_U * height_weight)
}

/// Elsasser's diffusivity factor: diffuse light crossing a layer of vertical optical depth τ is
/// transmitted about as e^(−5τ/3) (a beam at the mean slant of a Lambertian field).
pub const DIFFUSIVITY_FACTOR: f64 = 5.0 / 3.0;

/// The `approx` mode's ground term: light the ground reflects, scattered once toward the viewer,
/// per unit sun irradiance. units: m⁻¹ sr⁻¹.
///
/// The ground below the point, Lambertian with albedo a and irradiance E_g (direct and sky, per
/// unit sun irradiance), has radiance a E_g/π; the lower hemisphere sends it through the air
/// below, transmittance `transmittance_to_ground` along the vertical, into an isotropic phase
/// function: σ_s p_u 2π (a E_g/π) T^(5/3) = σ_s a E_g T^(5/3) / (2π). It is single scattering of
/// light the ground really reflects, so it adds energy nowhere.
pub fn approximate_ground_light(
    sigma_s: Spectrum,
    albedo: Spectrum,
    ground_irradiance: Spectrum,
    transmittance_to_ground: Spectrum,
) -> Spectrum {
    let diffuse_transmittance = Spectrum::new(
        transmittance_to_ground.x.max(0.0).powf(DIFFUSIVITY_FACTOR),
        transmittance_to_ground.y.max(0.0).powf(DIFFUSIVITY_FACTOR),
        transmittance_to_ground.z.max(0.0).powf(DIFFUSIVITY_FACTOR),
    );
    sigma_s * albedo * ground_irradiance * diffuse_transmittance / (2.0 * PI)
}

/// A radius a hair inside the shell [rb, rt], so that rays from it toward either boundary have
/// length > 0: 1 m in, or a quarter of the shell's thickness where that is less (a fixed 1 m
/// would put the point outside a shell thinner than 2 m).
#[inline]
pub fn inside_shell(r: Length, rb: Length, rt: Length) -> Length {
    let hair = (0.25 * (rt - rb)).min(1.0);
    r.max(rb + hair).min(rt - hair)
}

/// Precomputed tables of one atmosphere: transmittance to the top, Ψ_ms and the ground's sky
/// irradiance, all per unit sun irradiance.
#[derive(Clone, Debug)]
pub struct AtmosphereTables {
    pub bottom_radius: Length,
    pub top_radius: Length,
    /// T(r, μ) to the top boundary, for rays that miss the ground.
    pub transmittance: Table2,
    /// Ψ_ms(r, μ_s), Ψ_ms in sr⁻¹ (radiance per unit irradiance, per unit σ_s path), as its
    /// logarithm floored at `LOG_TABLE_FLOOR` (see `multiple_scattering`), with the dipole of
    /// the ground's reflected light in it (`ScatteringOrders`).
    pub multiple_scattering: OrderTable,
    /// E_sky(μ_s)/E_sun on the ground, μ_s from −1 to 1 at texel centres: every order of the
    /// sky's light, the ground's returns included.
    pub ground_irradiance: Vec<Spectrum>,
    /// The forward peaks' share s = f τ_s / τ_t of the optical depth to the top boundary at
    /// (r, μ) (`Atmosphere::with_forward_peaks_in_the_beam`), the layout of `transmittance`:
    /// from it, the light the peaks keep in the sun's beam (`forward_peak_light`). Kept as the
    /// share, a smooth function of (r, μ), rather than as e^(−τ′), which underflows f32 where the
    /// beam grazes the ground. 0 where the air has no forward peak.
    pub peak_share: Table2,
}

impl AtmosphereTables {
    /// Build all tables for `atmosphere` over a ground of `albedo`: the transmittance and the
    /// forward peaks' share of its optical depths, then the scattering orders one by one
    /// (`ScatteringOrders`).
    pub fn build(atmosphere: &Atmosphere, albedo: Spectrum) -> Self {
        let transmittance = build_transmittance_lut(atmosphere);
        let peak_share = if atmosphere.has_forward_peak() {
            build_forward_peak_share_lut(atmosphere)
        } else {
            Table2::new(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT)
        };
        let mut tables = Self {
            bottom_radius: atmosphere.bottom_radius,
            top_radius: atmosphere.top_radius,
            transmittance,
            multiple_scattering: OrderTable::new(MULTIPLE_SCATTERING_LUT_WIDTH, MULTIPLE_SCATTERING_LUT_HEIGHT),
            ground_irradiance: vec![Spectrum::ZERO; GROUND_IRRADIANCE_SIZE],
            peak_share,
        };
        let orders = ScatteringOrders::build(atmosphere, albedo, &tables);
        tables.multiple_scattering = orders.psi;
        tables.ground_irradiance = orders.ground_irradiance;
        tables
    }

    /// `build`, remembered: the tables of the last `SHARED_TABLES` atmospheres and grounds
    /// built in this process are kept and cloned (a few hundred kilobytes) instead of built
    /// again (seconds). They depend on nothing else — not on the sun, the camera or the
    /// picture — so a batch over sun angles or views (the Python bindings' datasets, a
    /// time-lapse) builds them once.
    pub fn shared(atmosphere: &Atmosphere, albedo: Spectrum) -> Self {
        type Entry = (Atmosphere, Spectrum, AtmosphereTables);
        static SHARED: std::sync::Mutex<Vec<Entry>> = std::sync::Mutex::new(Vec::new());
        // A panic elsewhere while the lock was held leaves whole entries: still usable.
        let lock = || SHARED.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        {
            let mut shared = lock();
            if let Some(i) = shared.iter().position(|(a, g, _)| a == atmosphere && *g == albedo) {
                let entry = shared.remove(i);
                let tables = entry.2.clone();
                shared.push(entry);
                return tables;
            }
        }
        // Built outside the lock: other threads' different atmospheres build in parallel.
        let tables = Self::build(atmosphere, albedo);
        let mut shared = lock();
        shared.push((atmosphere.clone(), albedo, tables.clone()));
        if shared.len() > SHARED_TABLES {
            shared.remove(0);
        }
        tables
    }

    /// Transmittance LUT lookup; 0 for rays that hit the ground. `r` is clamped into the shell.
    #[inline]
    pub fn transmittance_to_top(&self, r: Length, mu: Number) -> Spectrum {
        let r = r.clamp(self.bottom_radius, self.top_radius);
        if ray_intersects_ground(self.bottom_radius, r, mu) {
            return Spectrum::ZERO;
        }
        let (u, v) = transmittance_uv_from_r_mu(self.bottom_radius, self.top_radius, r, mu);
        self.transmittance.sample(u, v)
    }

    /// The forward peaks' share of the extinction along the beam to (r, μ), f τ_s / τ_t
    /// (`peak_share`). A straight ray below the horizon takes the horizon's share: the beam that
    /// arrives there is refracted round the limb (`forward_peak_light`), and 0 would switch the
    /// peaks' light off and on across the terminator.
    #[inline]
    pub fn forward_peak_share(&self, r: Length, mu: Number) -> Spectrum {
        let r = r.clamp(self.bottom_radius, self.top_radius);
        let mu_horizon = -(1.0 - (self.bottom_radius / r).powi(2)).max(0.0).sqrt();
        let (u, v) = transmittance_uv_from_r_mu(self.bottom_radius, self.top_radius, r, mu.max(mu_horizon));
        self.peak_share.sample(u, v)
    }

    /// The light the forward peaks keep in a beam that arrives with transmittance `t` at
    /// (r, μ), per unit sun irradiance: the light they scattered once along the way, t f τ_s =
    /// t s ln(1/t), s the peaks' share of the extinction (`forward_peak_share`). The `lut` mode
    /// scatters it toward the camera with the true phase functions, as the beam, and the first
    /// scattering order takes it with the beam (`ScatteringOrders`). `t` is the beam's own
    /// transmittance, bent by refraction or cut by a limb as it may be: the peaks' light follows
    /// the beam's path, whose optical depth is ln(1/t).
    ///
    /// Once, not as δ-M's transmittance T′ = e^(fτ) t would have it: along the limb, where the
    /// beam crosses hundreds of kilometres of haze (f τ_s of 5 and more at sunset), light
    /// forward-scattered again and again drifts off the beam's line and a sphere's paths let it
    /// out, where δ-M's plane-parallel beam keeps all of it; t s ln(1/t) is at most s/e of the
    /// sun's light. On the thin paths of a day sky the two agree.
    #[inline]
    pub fn forward_peak_light(&self, t: Spectrum, r: Length, mu: Number) -> Spectrum {
        let s = self.forward_peak_share(r, mu);
        let once = |t: f64, s: f64| if t > 0.0 && s > 0.0 { t * s * -t.min(1.0).ln() } else { 0.0 };
        Spectrum::new(once(t.x, s.x), once(t.y, s.y), once(t.z, s.z))
    }

    /// The sun's beam at (r, μ) with the light its forward peaks keep in it, T + T s ln(1/T)
    /// (`forward_peak_light`), 0 for rays that hit the ground.
    #[inline]
    pub fn peak_transmittance_to_top(&self, r: Length, mu: Number) -> Spectrum {
        let t = self.transmittance_to_top(r, mu);
        t + self.forward_peak_light(t, r, mu)
    }

    /// Ψ_ms lookup, interpolated in the logarithm. units: sr⁻¹.
    ///
    /// Through twilight Ψ_ms and E_sky fall by about e per degree of the sun's depression (four
    /// orders of magnitude from 4° to 12° below the horizon), and the tables' texels are 3.6° and
    /// 1.8° of μ_s apart. Interpolated linearly, an exponential between two texels is
    /// over-estimated by up to cosh of half the span: the LUT path's twilight sky came out
    /// 1.2–2.9× brighter than the reference path tracer's from 4° to 12° below the horizon.
    /// Interpolating ln Ψ is exact for an exponential and changes a smooth daylight table by less
    /// than its linear interpolation error.
    #[inline]
    pub fn multiple_scattering(&self, r: Length, mu_s: Number) -> Spectrum {
        sample_r_mu_s_log_table(&self.multiple_scattering.log_mean, self.bottom_radius, self.top_radius, r, mu_s)
    }

    /// The higher orders' source per unit sun irradiance at the point `rel` (from the centre)
    /// of a medium `medium`, toward a viewer looking along `view`, the sun along `omega_s`
    /// (`ScatteringOrders`): σ_s Ψ_ms + Σσ_s ḡ Ψ⃗_B · view. units: m⁻¹ sr⁻¹.
    #[inline]
    pub fn multiple_scattering_source(
        &self,
        rel: Position,
        view: Direction,
        omega_s: Direction,
        medium: &MediumSample,
    ) -> Spectrum {
        self.multiple_scattering.source(self.bottom_radius, self.top_radius, rel, view, omega_s, medium)
    }

    /// E_sky(μ_s)/E_sun on the ground, interpolated in the logarithm (as `multiple_scattering`).
    #[inline]
    pub fn ground_sky_irradiance(&self, mu_s: Number) -> Spectrum {
        sample_mu_s_log_table(&self.ground_irradiance, mu_s)
    }

    /// The sun's direct irradiance on the ground, E_0 = T_sun μ_s⁺ per unit sun irradiance.
    #[inline]
    pub fn ground_direct_irradiance(&self, mu_s: Number) -> Spectrum {
        self.transmittance_to_top(self.bottom_radius, mu_s) * mu_s.max(0.0)
    }

    /// The beam's irradiance on the ground with the light its forward peaks keep in it
    /// (`peak_transmittance_to_top`).
    #[inline]
    pub fn ground_peak_irradiance(&self, mu_s: Number) -> Spectrum {
        self.peak_transmittance_to_top(self.bottom_radius, mu_s) * mu_s.max(0.0)
    }
}

/// The scattered light of a field with mean A and dipole B⃗ (L ≈ A + B⃗·ω) toward a viewer
/// looking along v: Σ_c σ_s,c (A + ḡ_c B⃗·v), the dipole passed on by each phase function's mean
/// cosine. B⃗ is given as its vertical and sunward components over A (`ratios`), v by its
/// cosines with those axes (`view_cosines`). A two-term field can ask a strongly forward phase
/// for less than nothing (the back-scatter of light from below); the source is floored at 0.
///
/// With the quadrupole Q of the whole field (L ≈ A + B⃗·ω + ωᵀQω, Q traceless) the source is
/// Σ_c σ_s,c (A + ḡ_c B⃗·v + λ₂,c vᵀQv), λ₂ the phase function's second Legendre moment
/// (Funk–Hecke). Rayleigh's phase has no terms beyond P₂, so for air this is the scattering of
/// the field's whole angular shape, not an approximation of it. Q is given by its components
/// over A in the frame (vertical z, sunward x; y across, Q_yy = −Q_zz − Q_xx by tracelessness,
/// Q_xy = Q_yz = 0 by the solar plane's mirror symmetry) as [Q_zz, Q_xx, Q_xz]/A.
#[inline]
pub fn moments_source(
    mean: Spectrum,
    dipole_ratios: [Spectrum; 2],
    quadrupole_ratios: [Spectrum; 3],
    cosines: [Number; 2],
    medium: &MediumSample,
) -> Spectrum {
    let [vz, vx] = cosines;
    let vy2 = (1.0 - vz * vz - vx * vx).max(0.0);
    let dipole = dipole_ratios[0] * vz + dipole_ratios[1] * vx;
    let quadrupole = quadrupole_ratios[0] * (vz * vz - vy2)
        + quadrupole_ratios[1] * (vx * vx - vy2)
        + quadrupole_ratios[2] * (2.0 * vx * vz);
    (medium.sigma_s * mean + medium.sigma_s_mean_cosine * mean * dipole + medium.sigma_s_quadrupole * mean * quadrupole)
        .max(Spectrum::ZERO)
}

/// The cosines of a view direction with the dipole's axes at the point `rel` (from the centre):
/// the local vertical and the horizontal direction toward the sun (0 for a sun in the zenith or
/// the nadir, where the field has no horizontal dipole by symmetry).
#[inline]
pub fn view_cosines(rel: Position, view: Direction, omega_s: Direction) -> [Number; 2] {
    let up = rel.normalize();
    let horizontal = omega_s - up * omega_s.dot(up);
    let length = horizontal.length();
    let sunward = if length > 1e-9 { view.dot(horizontal) / length } else { 0.0 };
    [view.dot(up), sunward]
}

/// A table over the MS LUT's (r, μ_s) layout holding logarithms (`log_for_table`), read
/// bilinearly in the logarithm.
#[inline]
pub fn sample_r_mu_s_log_table(table: &Table2, rb: Length, rt: Length, r: Length, mu_s: Number) -> Spectrum {
    let (u, v) = multiple_scattering_uv_from_r_mu_s(rb, rt, r, mu_s);
    exp_from_log_table(table.sample(u, v))
}

/// A table of linear values over μ_s ∈ [−1, 1] at texel centres (the ground-irradiance layout),
/// interpolated in the logarithm.
#[inline]
pub fn sample_mu_s_log_table(table: &[Spectrum], mu_s: Number) -> Spectrum {
    let n = table.len();
    let x = ((0.5 + 0.5 * mu_s) * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
    let i = x.floor() as usize;
    let j = (i + 1).min(n - 1);
    let f = x - i as f64;
    let (a, b) = (log_for_table(table[i]), log_for_table(table[j]));
    exp_from_log_table(a * (1.0 - f) + b * f)
}

/// μ_s at texel `k` of the ground-irradiance layout.
#[inline]
pub fn ground_irradiance_mu_s(k: usize) -> Number {
    2.0 * (k as f64 + 0.5) / GROUND_IRRADIANCE_SIZE as f64 - 1.0
}

/// The orders summed one by one before the rest is closed as a geometric series: at least
/// `MIN_SCATTERING_ORDERS`, and `ORDERS_PER_OPTICAL_DEPTH` more per unit of the shell's
/// vertical scattering optical depth τ_s (its largest channel), at most
/// `MAX_SCATTERING_ORDERS`. Light diffusing through thick air reaches the ground many orders
/// late, so the series' ratio settles only after about 5τ_s orders: at ten times the air of
/// `earth-reference` (τ_s ≈ 2.7 at 440 nm; 20 orders by this rule) the ratios of the air's and
/// the ground's successive orders agree to 2·10⁻⁴ at 24 orders, where at 6 they were 0.84 and
/// 0.99 and the white furnace kept only 0.70 of its light (`tests/energy.rs`). On Earth
/// (τ_s ≈ 0.3–0.4: 8 orders) 6 orders and 16 give the same white furnace to 10⁻⁴.
pub fn scattering_orders(atmosphere: &Atmosphere) -> usize {
    let tau = atmosphere.vertical_scattering_optical_depth().max_element();
    let extra = (ORDERS_PER_OPTICAL_DEPTH * tau).ceil();
    if extra.is_finite() {
        (MIN_SCATTERING_ORDERS + extra as usize).min(MAX_SCATTERING_ORDERS)
    } else {
        MAX_SCATTERING_ORDERS
    }
}

/// How many atmospheres' tables `AtmosphereTables::shared` keeps: a scene's bodies and a few
/// scenes besides.
pub const SHARED_TABLES: usize = 8;

pub const MIN_SCATTERING_ORDERS: usize = 6;
pub const ORDERS_PER_OPTICAL_DEPTH: f64 = 5.0;
pub const MAX_SCATTERING_ORDERS: usize = 24;

/// The orders of scattered light, each from the one before, in the spirit of Hillaire 2020
/// §5.5: the light a point scatters after its first event depends on its radius and sun zenith
/// cosine only (the planet-only model: one sun, a uniform ground), and is kept as its first
/// moments (the mean A_n of L_{n−1} around the point, the dipole B⃗_n of its part the ground
/// reflected and the quadrupole Q_n of all of it, `Moments`).
///
/// L_n is the radiance after exactly n events (a scattering or a ground reflection); its
/// source at a point, toward a viewer looking along v, is S_1 = Σ_c σ_s,c p̃_c(ν) T̃_sun (the
/// phase functions clipped at their forward peaks, the beam with the peaks' light; see below)
/// and, for n ≥ 2, S_n = Σ_c σ_s,c (A_n + ḡ_c B⃗_n·v + λ₂,c vᵀQ_n v) (`gather_order`,
/// `moments_source`):
///
/// ```text
///   L_n(x, ω) = ∫ T(x, y) S_n(y) dt + T(x, g) (a/π) E_{n−1}(g),   E_0 = T̃_sun μ_g⁺,
///   E_n(μ_s)  = ∫_up L_n μ dω                          (the ground's irradiance of order n)
///   Ψ_ms = Σ_{n≥2} A_n,  Ψ⃗_B = Σ_{n≥2} B⃗_n,  E_sky = (T̃_sun − T_sun) μ_s⁺ + Σ_{n≥1} E_n.
/// ```
///
/// Hillaire sums the orders from the second on as L_2nd/(1 − f_ms), f_ms the share of isotropic
/// light a point's neighbourhood scatters back to it, which assumes every later order lights the
/// neighbourhood the way the second lights the point. It does not: under a low sun the air above
/// a point is lit better than the point, and the series fell 2–3 % short of the reference path
/// tracer's sky at a sun 80° from the zenith and 33 % short at 12° below the horizon; in air ten
/// times Earth's the neighbourhood's dimmer returns made it send up 1.03 of the light that came
/// in. Each order here takes its light from where the order before put it. After
/// K = `scattering_orders` orders the field has settled into its slowest-decaying shape, and the
/// rest is the geometric series of that shape's ratio ρ = ΣA_{K+1}/ΣA_K per channel (ρ < 1 for
/// any atmosphere that loses light to space or to absorption).
///
/// The light the ground reflects is not isotropic: it goes up, and a forward phase function
/// (aerosols, g ≈ 0.6–0.8) scatters it on upward rather than back down. Each order keeps, with
/// the mean A of all its light, the dipole B⃗ of the part the ground reflected (L ≈ A + B⃗·ω; B⃗
/// in the vertical plane of the sun by symmetry: a vertical and a sunward component), and a
/// phase function of mean cosine ḡ scatters it toward a viewer looking along v as A + ḡ B⃗·v
/// (`moments_source`), from one order to the next and toward the camera alike. Treated as
/// isotropic, the aerosols over a 0.3-albedo ground sent 8 % too much of its light back down in
/// the red (2 % of the sky's irradiance there). The dipole of the air's own light is left out:
/// a two-term field cannot hold the narrow aureole that forward scattering makes of it, and
/// kept, it put that light where it does not go, measured against the reference path tracer:
/// the zenith 7–9 % too bright under a sun on the horizon and 10–17 % at 6° below it (3–7 %
/// without), Mars' sky 90° from the sun bluer. Used toward the camera only, the dipole made the
/// white furnace send up 1.004 of its light at ten times Earth's air: the ground's light and the
/// sky's must come from the same transport.
///
/// The air's own light is not isotropic either, and Rayleigh scattering sees its quadrupole: in
/// twilight the light around a shadowed point comes from the sunlit air toward the sun, near the
/// horizon, and Rayleigh's phase sends (1 + cos²θ)·3/4 of it on, 3/4 toward a viewer below
/// looking up, not the isotropic 1. Rayleigh's phase ends at P₂, so a field's mean and
/// quadrupole are all it sees: each order keeps Q of its whole light, and the Rayleigh part of
/// the source passes it on with λ₂ = 1/10 (`PhaseFunction::quadrupole_transfer`); the
/// forward-peaked phases, whose series goes on, pass on only the mean and the ground's dipole.
/// Measured against the reference path tracer, the zenith at 9° and 12° below the horizon went
/// from 1.32 / 1.25 / 1.10 and 1.46 / 1.28 / 1.06 of the reference's (680 / 550 / 440 nm) to
/// 1.12 / 1.06 / 0.94 and 1.20 / 1.06 / 0.90, and the CDISORT validation's worst direction
/// from 3.3 % to 2.4 % at the ground and from 2.6 % to 1.5 % at the top (`tests/twilight.rs`,
/// `validate`).
///
/// A forward phase's peak (dust, haze: g ≈ 0.6–0.8) is narrower than any field these moments
/// can hold. Gathered into the mean of L_1, the aureole it makes round the sun was scattered on
/// as if it came from everywhere, and Mars' dusty sky 90° from the sun came out 13–15 % bluer
/// than the reference path tracer's (blue/red 0.606 against 0.526 under a sun 30° up: the
/// peak is wider in the red). So the peak stays in the sun's beam, as in δ-M (Wiscombe 1977)
/// and in DISORT's single-scattering correction (Nakajima & Tanaka 1988): each phase's share
/// f = λ₂ (`PhaseFunction::forward_peak`) goes on with the beam, which arrives as
/// T + T s ln(1/T) (s the peaks' share of the path's optical depth, `forward_peak_light`: their
/// light scattered once on the way); L_1 is the rest of the single scattering, each phase
/// clipped at its peak (`PhaseFunction::forward_peak_clip`: the phase's own value at every
/// wider angle); the camera's march scatters the peaks' light with the true phases, as it does
/// the beam (`Context::in_scattering`); the later orders see the air as it is; and E_sky takes
/// the peaks' light on the ground, since the renderer lights the ground with the beam's own T.
/// Measured against the reference: Mars' blue/red at 90° 0.529 against 0.526 (sun 30°), 0.553
/// against 0.545 (20°), 0.476 against 0.472 (60°). δ-M's own pair, σ_s(1 − f) with a
/// Henyey–Greenstein phase of mean cosine (g − f)/(1 − f) throughout, gave Mars the same but
/// sends 20–35 % more light sideways than the phase between 90° and 150°: the twilight zenith
/// 12° below the horizon came out 1.31× the reference's in the red (1.21× with the clipped
/// phase and the air as it is after the first order) and the sky's light on the ground 3.7 % low
/// against CDISORT. And its e^(fτ) beam is plane-parallel: along the limb, f τ_s reaches 5 at
/// sunset and the sky round the sun came out many times too bright.
pub struct ScatteringOrders {
    /// Σ_{n≥2} of the orders' light: Ψ_ms, its dipole and its quadrupole.
    pub psi: OrderTable,
    /// E_sky per texel of the ground-irradiance layout.
    pub ground_irradiance: Vec<Spectrum>,
}

/// The mean of the light around a point and the dipole of the part the ground reflected:
/// A = (1/4π) ∫ L dω and B⃗ = (3/4π) ∫ L_g ω dω, B⃗ by its vertical and sunward components.
#[derive(Clone, Copy, Debug, Default)]
pub struct Moments {
    pub mean: Spectrum,
    pub dipole: [Spectrum; 2],
    /// Q = (15/8π) ∫ L (ωωᵀ − I/3) dω of the whole field: [Q_zz, Q_xx, Q_xz] (`moments_source`).
    pub quadrupole: [Spectrum; 3],
}

impl std::ops::AddAssign for Moments {
    fn add_assign(&mut self, o: Self) {
        self.mean += o.mean;
        self.dipole[0] += o.dipole[0];
        self.dipole[1] += o.dipole[1];
        for (q, p) in self.quadrupole.iter_mut().zip(o.quadrupole) {
            *q += p;
        }
    }
}

impl std::ops::Mul<Spectrum> for Moments {
    type Output = Self;
    fn mul(self, w: Spectrum) -> Self {
        Self {
            mean: self.mean * w,
            dipole: [self.dipole[0] * w, self.dipole[1] * w],
            quadrupole: self.quadrupole.map(|q| q * w),
        }
    }
}

/// The values an order keeps per texel of the MS LUT's layout (`OrderTable`): ln A, the
/// dipole's two ratios B/A and the quadrupole's three Q/A. The GPU's tables hold them as as
/// many tables one above the other.
pub const ORDER_MOMENTS: usize = 6;
/// Bounds of the ratios a non-negative field can have: |B⃗| ≤ 3A, and |Q_ij| ≤ 5A (a single
/// beam along z has Q_zz = (15/8π)(2/3)·4πA = 5A).
pub const DIPOLE_RATIO_BOUND: f64 = 3.0;
pub const QUADRUPOLE_RATIO_BOUND: f64 = 5.0;

/// One order's light around each point of the MS LUT's layout (`Moments`): ln A and the
/// components of B⃗/A and Q/A.
#[derive(Clone, Debug)]
pub struct OrderTable {
    /// ln A (`log_for_table`). units of A: sr⁻¹ per unit sun irradiance.
    pub log_mean: Table2,
    /// B⃗/A, vertical and sunward, each in [−3, 3] (|B⃗| ≤ 3A for any L ≥ 0).
    pub dipole_ratio: [Table2; 2],
    /// Q/A, [Q_zz, Q_xx, Q_xz], each in [−5, 5] (`QUADRUPOLE_RATIO_BOUND`).
    pub quadrupole_ratio: [Table2; 3],
}

impl OrderTable {
    /// A placeholder of the layout's size, every texel 0 (ln A = 0, no dipole).
    pub fn new(width: usize, height: usize) -> Self {
        let table = || Table2::new(width, height);
        Self { log_mean: table(), dipole_ratio: [table(), table()], quadrupole_ratio: [table(), table(), table()] }
    }

    fn from_moments(width: usize, height: usize, moments: &[Moments]) -> Self {
        let mut t = Self::new(width, height);
        for (k, m) in moments.iter().enumerate() {
            t.log_mean.data[k] = log_for_table(m.mean);
            for c in 0..2 {
                t.dipole_ratio[c].data[k] = moment_ratio(m.mean, m.dipole[c], DIPOLE_RATIO_BOUND);
            }
            for c in 0..3 {
                t.quadrupole_ratio[c].data[k] = moment_ratio(m.mean, m.quadrupole[c], QUADRUPOLE_RATIO_BOUND);
            }
        }
        t
    }

    /// The moments at texel k.
    fn texel(&self, k: usize) -> Moments {
        let a = exp_from_log_table(self.log_mean.data[k]);
        Moments {
            mean: a,
            dipole: [a * self.dipole_ratio[0].data[k], a * self.dipole_ratio[1].data[k]],
            quadrupole: [0, 1, 2].map(|c| a * self.quadrupole_ratio[c].data[k]),
        }
    }

    /// The light scattered at `rel` toward a viewer along `view` (`moments_source`).
    pub fn source(
        &self,
        rb: Length,
        rt: Length,
        rel: Position,
        view: Direction,
        omega_s: Direction,
        medium: &MediumSample,
    ) -> Spectrum {
        let r = rel.length();
        let (u, v) = multiple_scattering_uv_from_r_mu_s(rb, rt, r, rel.dot(omega_s) / r);
        // The three tables share a layout: one footprint reads them all.
        let f = self.log_mean.footprint(u, v, (0, self.log_mean.height - 1));
        let mean = exp_from_log_table(self.log_mean.at(&f));
        let dipole = [self.dipole_ratio[0].at(&f), self.dipole_ratio[1].at(&f)];
        let quadrupole = [0, 1, 2].map(|c| self.quadrupole_ratio[c].at(&f));
        moments_source(mean, dipole, quadrupole, view_cosines(rel, view, omega_s), medium)
    }
}

/// A moment over the mean per channel, clamped to [−bound, bound]; 0 where A = 0.
fn moment_ratio(a: Spectrum, b: Spectrum, bound: f64) -> Spectrum {
    let f = |a: f64, b: f64| if a > 0.0 { (b / a).clamp(-bound, bound) } else { 0.0 };
    Spectrum::new(f(a.x, b.x), f(a.y, b.y), f(a.z, b.z))
}

/// What lights the ground in a ray's L_n: E_{n−1}.
#[derive(Clone, Copy)]
enum GroundLight<'a> {
    /// The sun's direct irradiance with its forward peaks' light, E_0 = T (1 + f τ_s) μ⁺
    /// (`peak_transmittance_to_top`).
    Direct,
    /// An order's irradiance table (ground-irradiance layout).
    Table(&'a [Spectrum]),
}

impl ScatteringOrders {
    pub fn build(atmosphere: &Atmosphere, albedo: Spectrum, tables: &AtmosphereTables) -> Self {
        let (w, h) = (MULTIPLE_SCATTERING_LUT_WIDTH, MULTIPLE_SCATTERING_LUT_HEIGHT);
        // L_1: G_2 from the sunlight scattered once out of the beam (the forward peaks keep
        // their light in it) and the direct light, the peaks' with it, the ground reflects.
        let clip: Vec<Spectrum> = atmosphere.constituents.iter().map(|c| c.phase.forward_peak_clip()).collect();
        let sun = OrderSource::Sun(&clip);
        let mut g = gather_order(atmosphere, tables, albedo, sun, GroundLight::Direct, FIRST_ORDER_SPHERE);
        let mut e_previous = ground_order(atmosphere, tables, sun);
        let mut psi = vec![Moments::default(); w * h];
        // E_sky: the peaks' light on the ground is the sky's to the renderer, which lights the
        // ground with the beam's own transmittance (the orders had it with E_0).
        let mut e_sky: Vec<Spectrum> = e_previous
            .iter()
            .enumerate()
            .map(|(k, e)| {
                let mu_s = ground_irradiance_mu_s(k);
                *e + (tables.ground_peak_irradiance(mu_s) - tables.ground_direct_irradiance(mu_s)).max(Spectrum::ZERO)
            })
            .collect();
        let mut mean_sum_previous = Spectrum::ZERO;
        let mut e_last = Vec::new();
        let add = |psi: &mut [Moments], g: &OrderTable, weight: Spectrum| {
            for (k, p) in psi.iter_mut().enumerate() {
                *p += g.texel(k) * weight;
            }
        };
        let mean_sum = |g: &OrderTable| (0..w * h).fold(Spectrum::ZERO, |s, k| s + g.texel(k).mean);
        for _ in 2..=scattering_orders(atmosphere) {
            // State: g = G_n, e_previous = E_{n−1}.
            add(&mut psi, &g, Spectrum::ONE);
            e_last = ground_order(atmosphere, tables, OrderSource::Order(&g));
            let g_next = gather_order(
                atmosphere,
                tables,
                albedo,
                OrderSource::Order(&g),
                GroundLight::Table(&e_previous),
                HIGHER_ORDER_SPHERE,
            );
            mean_sum_previous = mean_sum(&g);
            for (s, e) in e_sky.iter_mut().zip(&e_last) {
                *s += *e;
            }
            g = g_next;
            e_previous = e_last.clone();
        }
        // The tail: G_{K+1} (not yet added) and everything after it, and E_{K+1} onward.
        let rho = (mean_sum(&g) / mean_sum_previous.max(Spectrum::splat(f64::MIN_POSITIVE)))
            .min(Spectrum::splat(MAX_ORDER_RATIO));
        let tail = Spectrum::ONE / (Spectrum::ONE - rho);
        add(&mut psi, &g, tail);
        for (s, e) in e_sky.iter_mut().zip(&e_last) {
            *s += *e * rho * tail;
        }
        Self { psi: OrderTable::from_moments(w, h, &psi), ground_irradiance: e_sky }
    }
}

/// The largest ratio of successive orders the tail's series accepts: an atmosphere that keeps
/// all but 0.1 % of its light per order (it cannot keep it all: light escapes at the top).
pub const MAX_ORDER_RATIO: f64 = 0.999;

/// The sphere quadratures (zenith bands × azimuths over [0, π]) of the second order's gather and
/// of the later ones'.
const FIRST_ORDER_SPHERE: (usize, usize) = (MS_SPHERE_MU_SAMPLES, MS_SPHERE_PHI_SAMPLES);
const HIGHER_ORDER_SPHERE: (usize, usize) = (HIGHER_ORDER_MU_SAMPLES, HIGHER_ORDER_PHI_SAMPLES);

/// The source of the rays of one order.
#[derive(Clone, Copy)]
enum OrderSource<'a> {
    /// Sunlight scattered once out of the beam: L_1, each constituent's phase clipped at its
    /// forward peak (`PhaseFunction::forward_peak_clip`, one value per constituent).
    Sun(&'a [Spectrum]),
    /// Order n's light around each point, scattered on (`OrderTable::source`): L_n.
    Order(&'a OrderTable),
}

/// Order n+1's light over the MS LUT's (r, μ_s) layout: the moments of L_n around each point.
fn gather_order(
    atmosphere: &Atmosphere,
    tables: &AtmosphereTables,
    albedo: Spectrum,
    source: OrderSource,
    ground: GroundLight,
    (n_mu, n_phi): (usize, usize),
) -> OrderTable {
    use rayon::prelude::*;
    let (rb, rt) = (atmosphere.bottom_radius, atmosphere.top_radius);
    let (w, h) = (MULTIPLE_SCATTERING_LUT_WIDTH, MULTIPLE_SCATTERING_LUT_HEIGHT);
    // The point is on the z axis and the sun in the xz plane, +x toward its azimuth, so the
    // field is mirror-symmetric in φ ↦ −φ: integrate φ over [0, π] and double each weight.
    let d_omega = 4.0 * PI / (n_mu * 2 * n_phi) as f64 * 2.0;
    let directions: Vec<Direction> = (0..n_mu * n_phi)
        .map(|d| {
            let (i, j) = (d / n_phi, d % n_phi);
            let mu = 1.0 - 2.0 * (i as f64 + 0.5) / n_mu as f64;
            let sin_theta = (1.0 - mu * mu).sqrt();
            let phi = PI * (j as f64 + 0.5) / n_phi as f64;
            Direction::new(sin_theta * phi.cos(), sin_theta * phi.sin(), mu)
        })
        .collect();
    // A row is one radius: its points and so its rays are the same in every column (μ_s moves
    // only the sun), so a later order's rays are marched once per row (`PointRays`).
    let rows: Vec<Vec<Moments>> = (0..h)
        .into_par_iter()
        .map(|row| {
            let v = (row as f64 + 0.5) / h as f64;
            let r = r_mu_s_from_multiple_scattering_uv(rb, rt, 0.5, v).0;
            let x = Position::new(0.0, 0.0, inside_shell(r, rb, rt));
            let rays = PointRays::new(atmosphere, x, directions.iter().copied(), source);
            (0..w)
                .map(|column| {
                    let u = (column as f64 + 0.5) / w as f64;
                    let mu_s = r_mu_s_from_multiple_scattering_uv(rb, rt, u, v).1;
                    let omega_s = Direction::new((1.0 - mu_s * mu_s).max(0.0).sqrt(), 0.0, mu_s);
                    let mut m = Moments::default();
                    for (d, &omega) in directions.iter().enumerate() {
                        let (l, reflected) = rays.order_radiance(tables, albedo, d, omega, omega_s, ground);
                        let mu = omega.z;
                        m.mean += l * (P_U * d_omega);
                        m.dipole[0] += reflected * (3.0 * P_U * mu * d_omega);
                        m.dipole[1] += reflected * (3.0 * P_U * omega.x * d_omega);
                        let q = l * (15.0 / (8.0 * PI) * d_omega);
                        m.quadrupole[0] += q * (mu * mu - 1.0 / 3.0);
                        m.quadrupole[1] += q * (omega.x * omega.x - 1.0 / 3.0);
                        m.quadrupole[2] += q * (omega.x * mu);
                    }
                    m
                })
                .collect()
        })
        .collect();
    OrderTable::from_moments(w, h, &rows.concat())
}

/// The rays of an order's gather from one point x, one per direction of its quadrature. A later
/// order's source is per unit σ_s (`OrderTable::source`), so its rays take no phase value (ones:
/// `sample`'s σ_s p is unused) and serve every sun: they are marched once. The first order's
/// phase values depend on ν = ω·ω_s, so its rays are marched for each sun.
struct PointRays<'a> {
    source: OrderSource<'a>,
    rays: Rays<'a>,
}

enum Rays<'a> {
    /// A later order's, by direction.
    Shared(Vec<PlanetRay>),
    /// The first order's, marched when asked for.
    PerSun { atmosphere: &'a Atmosphere, x: Position, clip: &'a [Spectrum] },
}

impl<'a> PointRays<'a> {
    fn new(
        atmosphere: &'a Atmosphere,
        x: Position,
        directions: impl Iterator<Item = Direction>,
        source: OrderSource<'a>,
    ) -> Self {
        let rays = match source {
            OrderSource::Order(_) => {
                let unit = vec![Spectrum::ONE; atmosphere.constituents.len()];
                Rays::Shared(directions.map(|omega| PlanetRay::trace(atmosphere, x, omega, &unit)).collect())
            }
            OrderSource::Sun(clip) => Rays::PerSun { atmosphere, x, clip },
        };
        Self { source, rays }
    }

    /// `order_radiance` along direction `d` (ω) of the quadrature, the sun along ω_s.
    fn order_radiance(
        &self,
        tables: &AtmosphereTables,
        albedo: Spectrum,
        d: usize,
        omega: Direction,
        omega_s: Direction,
        ground: GroundLight,
    ) -> (Spectrum, Spectrum) {
        match &self.rays {
            Rays::Shared(rays) => order_radiance(tables, albedo, &rays[d], omega_s, self.source, ground),
            Rays::PerSun { atmosphere, x, clip } => {
                // Each constituent's phase at ν, clipped at its forward peak.
                let nu = omega.dot(omega_s);
                let phase: Vec<Spectrum> = atmosphere
                    .phase_values(nu)
                    .into_iter()
                    .zip(clip.iter())
                    .map(|(p, c)| clip_forward_peak(p, *c, nu))
                    .collect();
                let ray = PlanetRay::trace(atmosphere, *x, omega, &phase);
                order_radiance(tables, albedo, &ray, omega_s, self.source, ground)
            }
        }
    }
}

/// L_n(x, ω) along `ray` (traced by `PointRays`): the order's source gathered along it, and
/// the ground it reaches lit by E_{n−1}; (the whole, the part the ground reflected).
fn order_radiance(
    tables: &AtmosphereTables,
    albedo: Spectrum,
    ray: &PlanetRay,
    omega_s: Direction,
    source: OrderSource,
    ground: GroundLight,
) -> (Spectrum, Spectrum) {
    let l = ray.radiance(tables, omega_s, source);
    let Some(g) = ray.ground else { return (l, Spectrum::ZERO) };
    let mu_g = g.dot(omega_s) / g.length();
    let e = match ground {
        GroundLight::Direct => tables.ground_peak_irradiance(mu_g),
        GroundLight::Table(e) => sample_mu_s_log_table(e, mu_g),
    };
    let reflected = ray.throughput * e * albedo / PI;
    (l + reflected, reflected)
}

/// E_n(μ_s) = ∫_up L_n μ dω at the ground, per texel of the ground-irradiance layout. Upward
/// rays from the ground never meet it again, so only the air's source counts.
fn ground_order(atmosphere: &Atmosphere, tables: &AtmosphereTables, source: OrderSource) -> Vec<Spectrum> {
    use rayon::prelude::*;
    let (rb, rt) = (atmosphere.bottom_radius, atmosphere.top_radius);
    let x = Position::new(0.0, 0.0, inside_shell(rb, rb, rt));
    let directions = hemisphere_directions();
    // As a row of `gather_order`'s: a later order's rays serve every sun.
    let rays = PointRays::new(atmosphere, x, directions.iter().map(|&(omega, _)| omega), source);
    (0..GROUND_IRRADIANCE_SIZE)
        .into_par_iter()
        .map(|k| {
            let mu_s = ground_irradiance_mu_s(k);
            let omega_s = Direction::new((1.0 - mu_s * mu_s).max(0.0).sqrt(), 0.0, mu_s);
            let mut e = Spectrum::ZERO;
            for (d, &(omega, weight)) in directions.iter().enumerate() {
                let l = rays.order_radiance(tables, Spectrum::ZERO, d, omega, omega_s, GroundLight::Direct);
                e += l.0 * weight;
            }
            e
        })
        .collect()
}

/// The ground-irradiance quadrature of ∫_up L(ω) μ dω, as (ω, μ dω): zenith bands uniform in μ
/// over (0, 1] (dω = dμ dφ) × azimuths over the half-range [0, π], doubled by the solar-plane
/// symmetry.
fn hemisphere_directions() -> Vec<(Direction, Number)> {
    let d_mu = 1.0 / GROUND_IRRADIANCE_MU_SAMPLES as f64;
    let d_phi = PI / GROUND_IRRADIANCE_PHI_SAMPLES as f64;
    let mut directions = Vec::with_capacity(GROUND_IRRADIANCE_MU_SAMPLES * GROUND_IRRADIANCE_PHI_SAMPLES);
    for i in 0..GROUND_IRRADIANCE_MU_SAMPLES {
        let mu = (i as f64 + 0.5) * d_mu;
        let sin_theta = (1.0 - mu * mu).sqrt();
        for j in 0..GROUND_IRRADIANCE_PHI_SAMPLES {
            let phi = (j as f64 + 0.5) * d_phi;
            directions
                .push((Direction::new(sin_theta * phi.cos(), sin_theta * phi.sin(), mu), mu * d_mu * d_phi * 2.0));
        }
    }
    directions
}

/// The smallest value the logarithmic tables hold: their zero. 1e-30 is far below any radiance
/// the model can produce from a unit sun and far above f32's smallest normal number.
pub const LOG_TABLE_FLOOR: f64 = 1e-30;

/// ln max(x, `LOG_TABLE_FLOOR`) per channel, for a table interpolated in the logarithm.
#[inline]
pub fn log_for_table(x: Spectrum) -> Spectrum {
    Spectrum::new(x.x.max(LOG_TABLE_FLOOR).ln(), x.y.max(LOG_TABLE_FLOOR).ln(), x.z.max(LOG_TABLE_FLOOR).ln())
}

/// The inverse of `log_for_table`, with the floor mapped back to 0.
#[inline]
pub fn exp_from_log_table(x: Spectrum) -> Spectrum {
    let f = |v: f64| if v <= LOG_TABLE_FLOOR.ln() { 0.0 } else { v.exp() };
    Spectrum::new(f(x.x), f(x.y), f(x.z))
}

/// Transmittance LUT: exact optical depth to the top at each texel's (r, μ).
pub fn build_transmittance_lut(atmosphere: &Atmosphere) -> Table2 {
    Table2::from_fn(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT, |u, v| {
        beer_lambert(texel_optical_depth(atmosphere, atmosphere, u, v))
    })
}

/// The forward peaks' share of the optical depth to the top at each texel's (r, μ): (τ − τ′)/τ,
/// τ′ that of the air less its peaks (`AtmosphereTables::peak_share`); 0 where τ = 0.
pub fn build_forward_peak_share_lut(atmosphere: &Atmosphere) -> Table2 {
    let beam = atmosphere.with_forward_peaks_in_the_beam();
    Table2::from_fn(TRANSMITTANCE_LUT_WIDTH, TRANSMITTANCE_LUT_HEIGHT, |u, v| {
        let tau = texel_optical_depth(atmosphere, atmosphere, u, v);
        let tau_less_peaks = texel_optical_depth(atmosphere, &beam, u, v);
        let share = |t: f64, t_less: f64| if t > 0.0 { ((t - t_less) / t).clamp(0.0, 1.0) } else { 0.0 };
        Spectrum::new(share(tau.x, tau_less_peaks.x), share(tau.y, tau_less_peaks.y), share(tau.z, tau_less_peaks.z))
    })
}

/// The optical depth of `medium` to the top of `shell` along the ray of a transmittance-layout
/// texel (u, v); 0 for a ray that misses the shell.
fn texel_optical_depth(shell: &Atmosphere, medium: &Atmosphere, u: Number, v: Number) -> Spectrum {
    let (rb, rt) = (shell.bottom_radius, shell.top_radius);
    let (r, mu) = r_mu_from_transmittance_uv(rb, rt, u, v);
    let x = Position::new(0.0, 0.0, r);
    let omega = Direction::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    match ray_sphere_intersections(x, omega, Position::ZERO, rt) {
        Some((_, t1)) => optical_depth(medium, x, omega, 0.0, t1.max(0.0), LIGHT_PATH_SEGMENTS),
        None => Spectrum::ZERO,
    }
}

/// Midpoints and lengths of `n` steps over [0, t_max] along a ray from radius-vector `x`, crowded
/// quadratically toward the line's lowest point (clamped to the segment), like `optical_depth`.
pub fn march_steps(x: Position, omega: Direction, t_max: Length, n: usize, mut f: impl FnMut(Length, Length)) {
    let t_ca = (-x.dot(omega)).clamp(0.0, t_max);
    let n_before = ((n as f64 * t_ca / t_max).round() as usize).min(n);
    let n_after = n - n_before;
    // Steps before the lowest point, walked forward, narrowing toward it.
    for i in (0..n_before).rev() {
        let u0 = i as f64 / n_before as f64;
        let u1 = (i + 1) as f64 / n_before as f64;
        let (s0, s1) = (t_ca - t_ca * u1 * u1, t_ca - t_ca * u0 * u0);
        f(0.5 * (s0 + s1), s1 - s0);
    }
    let rest = t_max - t_ca;
    for i in 0..n_after {
        let u0 = i as f64 / n_after as f64;
        let u1 = (i + 1) as f64 / n_after as f64;
        let (s0, s1) = (t_ca + rest * u0 * u0, t_ca + rest * u1 * u1);
        f(0.5 * (s0 + s1), s1 - s0);
    }
}

/// Energy-conserving integral over one step of constant coefficients (Hillaire 2020 §5.6.3):
/// ∫₀^Δ e^(−σ_t s) S ds = S (1 − e^(−σ_t Δ)) / σ_t, with its limit S Δ as σ_t → 0.
#[inline]
pub fn integrate_step(source: Spectrum, sigma_t: Spectrum, step_transmittance: Spectrum, dt: Length) -> Spectrum {
    let f = |s: f64, st: f64, tr: f64| {
        if st > 1e-12 {
            s * (1.0 - tr) / st
        } else {
            s * dt
        }
    };
    Spectrum::new(
        f(source.x, sigma_t.x, step_transmittance.x),
        f(source.y, sigma_t.y, step_transmittance.y),
        f(source.z, sigma_t.z, step_transmittance.z),
    )
}

/// One ray of an order's integrals in the planet-only model, from x along ω to the top or the
/// ground, marched once: each step's point and medium, and the transmittance to it. What the
/// ray gathers depends on the sun (`radiance`); its steps do not, so the rays of one point
/// serve every sun (`gather_order`'s rows).
struct PlanetRay {
    rb: Length,
    rt: Length,
    omega: Direction,
    steps: Vec<PlanetRayStep>,
    /// T from x to the ray's end.
    throughput: Spectrum,
    /// Where the ray meets the ground, if it does.
    ground: Option<Position>,
}

/// One step of a `PlanetRay`.
struct PlanetRayStep {
    p: Position,
    r: Length,
    dt: Length,
    medium: MediumSample,
    /// e^(−σ_t Δ) over the step.
    step_transmittance: Spectrum,
    /// T from x to the step's start.
    throughput: Spectrum,
}

impl PlanetRay {
    /// March `MS_MARCH_STEPS` steps; `phase` holds each constituent's phase value for the
    /// medium's σ_s p (`PointRays`).
    fn trace(atmosphere: &Atmosphere, x: Position, omega: Direction, phase: &[Spectrum]) -> Self {
        let (rb, rt) = (atmosphere.bottom_radius, atmosphere.top_radius);
        let r = x.length();
        let mu = x.dot(omega) / r;
        let hits_ground = ray_intersects_ground(rb, r, mu);
        let t_max = if hits_ground {
            crate::lut::distance_to_bottom_atmosphere_boundary(rb, r, mu)
        } else {
            crate::lut::distance_to_top_atmosphere_boundary(rt, r, mu)
        };
        let mut steps = Vec::with_capacity(MS_MARCH_STEPS);
        let mut throughput = Spectrum::ONE;
        march_steps(x, omega, t_max, MS_MARCH_STEPS, |t, dt| {
            let p = x + omega * t;
            let r_p = p.length();
            let medium = atmosphere.sample(r_p - rb, phase);
            let step_transmittance = beer_lambert(medium.sigma_t * dt);
            steps.push(PlanetRayStep { p, r: r_p, dt, medium, step_transmittance, throughput });
            throughput *= step_transmittance;
        });
        Self { rb, rt, omega, steps, throughput, ground: hits_ground.then(|| x + omega * t_max) }
    }

    /// The radiance the ray gathers from `source` under a sun along `omega_s`.
    fn radiance(&self, tables: &AtmosphereTables, omega_s: Direction, source: OrderSource) -> Spectrum {
        let mut radiance = Spectrum::ZERO;
        for s in &self.steps {
            let mu_s = s.p.dot(omega_s) / s.r;
            let gathered = match source {
                // Sunlight scattered once out of the beam, with its forward peaks' light
                // (`peak_transmittance_to_top`): the phase values are in the medium.
                OrderSource::Sun(_) => s.medium.sigma_s_phase * tables.peak_transmittance_to_top(s.r, mu_s),
                // Toward x the light travels along −ω: a viewer at x looks along ω.
                OrderSource::Order(order) => order.source(self.rb, self.rt, s.p, self.omega, omega_s, &s.medium),
            };
            radiance += s.throughput * integrate_step(gathered, s.medium.sigma_t, s.step_transmittance, s.dt);
        }
        radiance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn march_steps_cover_the_segment_exactly() {
        for (x, omega) in [
            (Position::new(0.0, 0.0, 6.4e6), Direction::Z),
            (Position::new(0.0, 0.0, 6.4e6), Direction::X),
            (Position::new(0.0, -1e6, 6.37e6), Direction::Y),
        ] {
            let mut total = 0.0;
            let mut last_end = 0.0;
            march_steps(x, omega, 2e6, 37, |t, dt| {
                assert!((t - dt / 2.0 - last_end).abs() < 1e-6, "gap before step at {t}");
                last_end = t + dt / 2.0;
                total += dt;
            });
            assert!((total - 2e6).abs() < 1e-6);
        }
    }

    #[test]
    fn integrate_step_is_exact_for_constant_coefficients() {
        let sigma_t = Spectrum::new(1e-5, 2e-5, 0.0);
        let dt = 1e4;
        let s = integrate_step(Spectrum::ONE, sigma_t, beer_lambert(sigma_t * dt), dt);
        assert!((s.x - (1.0 - (-0.1f64).exp()) / 1e-5).abs() < 1e-6);
        assert_eq!(s.z, dt);
    }
}
