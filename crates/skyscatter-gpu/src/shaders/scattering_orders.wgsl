// Passes: the scattering orders one by one (`ScatteringOrders::build`), then Ψ_ms, its dipole,
// its quadrupole and the ground's sky irradiance from their sum (`Pass::atmosphere_tables`
// lists the order).
//
// Each order's light around the MS LUT's points (`Moments`: its mean A, its dipole B⃗ by the
// vertical and the sunward component, its quadrupole by Q_zz, Q_xx, Q_xz; M = ORDER_MOMENTS
// values per texel) and its irradiance on the ground live in `scattering_orders`, a storage
// buffer laid out per body (in vec4s, xyz used):
//
//   [order_slot(s) + Mk]          ln A of texel k of slot s (two slots: order n is in n % 2)
//   [order_slot(s) + Mk + 1 … 5]  B_vertical/A, B_sunward/A, Q_zz/A, Q_xx/A, Q_xz/A
//   [PSI_SUM + Mk + 0 … 5]        Σ A, Σ B_vertical, … Σ Q_xz over the orders so far
//   [ground_slot(s) + k]          E_n of ground-irradiance texel k, order n in slot n % 2
//   [GROUND_SUM + k]              Σ E_n
//
// A pass reads one slot and writes the other, so no texel is read and written by one dispatch.

const ORDER_TEXELS: u32 = MULTIPLE_SCATTERING_LUT_WIDTH * MULTIPLE_SCATTERING_LUT_HEIGHT;
const PSI_SUM: u32 = 2u * ORDER_MOMENTS * ORDER_TEXELS;
const GROUND_SUM: u32 = 3u * ORDER_MOMENTS * ORDER_TEXELS + 2u * GROUND_IRRADIANCE_SIZE;
const ORDERS_STRIDE: u32 = 3u * ORDER_MOMENTS * ORDER_TEXELS + 3u * GROUND_IRRADIANCE_SIZE;
/// The slot marker of the sun's own light (L_1's source, `OrderSource::Sun`).
const SUN_SOURCE: u32 = 2u;

const MS_SPHERE_DIRECTIONS: u32 = MS_SPHERE_MU_SAMPLES * MS_SPHERE_PHI_SAMPLES;
const HIGHER_ORDER_DIRECTIONS: u32 = HIGHER_ORDER_MU_SAMPLES * HIGHER_ORDER_PHI_SAMPLES;
const GROUND_IRRADIANCE_DIRECTIONS: u32 = GROUND_IRRADIANCE_MU_SAMPLES * GROUND_IRRADIANCE_PHI_SAMPLES;

fn order_slot(layer: u32, slot: u32) -> u32 {
    return layer * ORDERS_STRIDE + slot * ORDER_MOMENTS * ORDER_TEXELS;
}

fn ground_slot(layer: u32, slot: u32) -> u32 {
    return layer * ORDERS_STRIDE + 3u * ORDER_MOMENTS * ORDER_TEXELS + slot * GROUND_IRRADIANCE_SIZE;
}

/// The moments of texel k of a slot: A, B_vertical, B_sunward, Q_zz, Q_xx, Q_xz
/// (`OrderTable::texel`).
fn order_texel(layer: u32, slot: u32, k: u32) -> array<Spectrum, ORDER_MOMENTS> {
    let base = order_slot(layer, slot) + ORDER_MOMENTS * k;
    let a = exp_from_log_table(scattering_orders[base].xyz);
    var m: array<Spectrum, ORDER_MOMENTS>;
    m[0] = a;
    for (var c = 1u; c < ORDER_MOMENTS; c++) {
        m[c] = a * scattering_orders[base + c].xyz;
    }
    return m;
}

/// `OrderTable::source`: the order's light scattered at `rel` toward a viewer along `view`,
/// ln A and the ratios each interpolated bilinearly.
fn order_source(layer: u32, slot: u32, rel: Position, view: Direction, omega_s: Direction, medium: MediumSample) -> Spectrum {
    let a = &scene.bodies[layer].atmosphere;
    let r = length(rel);
    let uv = multiple_scattering_uv_from_r_mu_s(a.bottom_radius, a.top_radius, r, dot(rel, omega_s) / r);
    let size = vec2<u32>(MULTIPLE_SCATTERING_LUT_WIDTH, MULTIPLE_SCATTERING_LUT_HEIGHT);
    let t = bilinear_taps(uv, size, 0u, MULTIPLE_SCATTERING_LUT_HEIGHT - 1u);
    let base = order_slot(layer, slot);
    let k00 = base + ORDER_MOMENTS * (t.lo.y * size.x + t.lo.x);
    let k10 = base + ORDER_MOMENTS * (t.lo.y * size.x + t.hi.x);
    let k01 = base + ORDER_MOMENTS * (t.hi.y * size.x + t.lo.x);
    let k11 = base + ORDER_MOMENTS * (t.hi.y * size.x + t.hi.x);
    var m: array<Spectrum, ORDER_MOMENTS>;
    for (var c = 0u; c < ORDER_MOMENTS; c++) {
        m[c] = bilinear_mix(scattering_orders[k00 + c].xyz, scattering_orders[k10 + c].xyz, scattering_orders[k01 + c].xyz, scattering_orders[k11 + c].xyz, t.f);
    }
    return moments_source(m, view_cosines(rel, view, omega_s), medium);
}

/// `sample_mu_s_log_table` on a ground slot: E at μ_s, interpolated in the logarithm.
fn ground_order_irradiance(layer: u32, slot: u32, mu_s: Number) -> Spectrum {
    let n = GROUND_IRRADIANCE_SIZE;
    let x = clamp((0.5 + 0.5 * mu_s) * f32(n) - 0.5, 0.0, f32(n - 1u));
    let i = u32(floor(x));
    let j = min(i + 1u, n - 1u);
    let f = x - f32(i);
    let base = ground_slot(layer, slot);
    let l = log_for_table(scattering_orders[base + i].xyz) * (1.0 - f) + log_for_table(scattering_orders[base + j].xyz) * f;
    return select(exp(l), Spectrum(0.0), l <= Spectrum(log(LOG_TABLE_FLOOR)));
}

/// What `march_planet_ray` gathered: radiance, T to the end, and the ground point (the CPU's
/// `PlanetRay` keeps the steps as well, to gather a row's suns from one march; here one
/// workgroup is one texel, one invocation one direction, and each ray is marched for its sun).
struct PlanetRay {
    radiance: Spectrum,
    throughput: Spectrum,
    ground: Position,
    hits_ground: bool,
}

/// `PlanetRay::trace` and `PlanetRay::radiance` in one: march a ray of the planet-only model from x (relative to the centre) with
/// the sun along ω_s, gathering the sunlight scattered once (`source` = SUN_SOURCE, phase
/// values in `ray_phase_values[0]`) or the light of the order in slot `source`.
fn march_planet_ray(layer: u32, x: Position, omega: Direction, omega_s: Direction, source: u32) -> PlanetRay {
    let a = &scene.bodies[layer].atmosphere;
    let r = length(x);
    let mu = dot(x, omega) / r;
    let hits_ground = ray_intersects_ground(a.bottom_radius, r, mu);
    var t_max: f32;
    if (hits_ground) {
        t_max = distance_to_bottom_atmosphere_boundary(a.bottom_radius, r, mu);
    } else {
        t_max = distance_to_top_atmosphere_boundary(a.top_radius, r, mu);
    }
    var out = PlanetRay(Spectrum(0.0), Spectrum(1.0), x + omega * t_max, hits_ground);
    for (var k = 0u; k < MS_MARCH_STEPS; k++) {
        let step = march_step(x, omega, t_max, MS_MARCH_STEPS, k);
        let t = step.x;
        let dt = step.y;
        let p = x + omega * t;
        let r_p = length(p);
        let medium = sample_medium(layer, r_p - a.bottom_radius, 0u);
        let mu_s = dot(p, omega_s) / r_p;
        var s: Spectrum;
        if (source == SUN_SOURCE) {
            s = medium.sigma_s_phase * transmittance_to_top(layer, r_p, mu_s);
        } else {
            // Toward x the light travels along −ω: a viewer at x looks along ω.
            s = order_source(layer, source, p, omega, omega_s, medium);
        }
        let step_transmittance = beer_lambert(medium.sigma_t * dt);
        out.radiance += out.throughput * integrate_step(s, medium.sigma_t, step_transmittance, dt);
        out.throughput *= step_transmittance;
    }
    return out;
}

var<workgroup> partial_mean: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;
var<workgroup> partial_vertical: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;
var<workgroup> partial_sunward: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;
var<workgroup> partial_zz: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;
var<workgroup> partial_xx: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;
var<workgroup> partial_xz: array<vec3<f32>, MS_SPHERE_DIRECTIONS>;

/// `gather_order`: one workgroup per texel and layer, one invocation per direction of the
/// sphere. Reads the order in slot `source` (or the sun) and the ground's E in `ground`
/// (SUN_SOURCE: the direct beam), writes the next order into `target_slot`, and adds the order read
/// to the sums (`first`: starts them at 0). The sphere has `n_mu` × `n_phi` directions, one per
/// invocation (`FIRST_ORDER_SPHERE`, `HIGHER_ORDER_SPHERE`).
fn gather_order(group: vec3<u32>, lid: u32, source: u32, ground: u32, target_slot: u32, first: bool, n_mu: u32, n_phi: u32) {
    // L_1 is the sunlight scattered out of the beam, which keeps the forward peaks
    // (`ScatteringOrders::build`).
    forward_peaks_in_beam = source == SUN_SOURCE;
    let layer = group.z;
    let valid = layer < scene.body_count && scene.bodies[layer].has_atmosphere != 0u;
    if (valid) {
        let body = &scene.bodies[layer];
        let rb = body.atmosphere.bottom_radius;
        let rt = body.atmosphere.top_radius;
        let u = (f32(group.x) + 0.5) / f32(MULTIPLE_SCATTERING_LUT_WIDTH);
        let v = (f32(group.y) + 0.5) / f32(MULTIPLE_SCATTERING_LUT_HEIGHT);
        let r_mu_s = r_mu_s_from_multiple_scattering_uv(rb, rt, u, v);
        let x = Position(0.0, 0.0, inside_shell(r_mu_s.x, rb, rt));
        let mu_s = r_mu_s.y;
        let omega_s = Direction(sqrt(max((1.0 - mu_s) * (1.0 + mu_s), 0.0)), 0.0, mu_s);
        // φ over [0, π] with doubled weights: the sun lies in the xz plane.
        let d_omega = 4.0 * PI / f32(n_mu * 2u * n_phi) * 2.0;
        let i = lid / n_phi;
        let j = lid % n_phi;
        let mu = 1.0 - 2.0 * (f32(i) + 0.5) / f32(n_mu);
        let sin_theta = sqrt(max((1.0 - mu) * (1.0 + mu), 0.0));
        let phi = PI * (f32(j) + 0.5) / f32(n_phi);
        let omega = Direction(sin_theta * cos(phi), sin_theta * sin(phi), mu);
        set_ray_phase_values(layer, 0u, dot(omega, omega_s));
        let ray = march_planet_ray(layer, x, omega, omega_s, source);
        var l = ray.radiance;
        // The light the ground reflected, whose dipole the order keeps (`order_radiance`).
        var reflected = Spectrum(0.0);
        if (ray.hits_ground) {
            let g = ray.ground;
            let mu_g = dot(g, omega_s) / length(g);
            var e: Spectrum;
            if (ground == SUN_SOURCE) {
                e = transmittance_to_top(layer, rb, mu_g) * max(mu_g, 0.0);
            } else {
                e = ground_order_irradiance(layer, ground, mu_g);
            }
            reflected = ray.throughput * e * body.albedo.xyz / PI;
            l += reflected;
        }
        // The point is on the z axis and the sun in the xz plane, +x toward its azimuth.
        partial_mean[lid] = l * (P_U * d_omega);
        partial_vertical[lid] = reflected * (3.0 * P_U * mu * d_omega);
        partial_sunward[lid] = reflected * (3.0 * P_U * omega.x * d_omega);
        // The quadrupole of the whole field, (15/8π) ∫ L (ωωᵀ − I/3) dω.
        let q = l * (15.0 / (8.0 * PI) * d_omega);
        partial_zz[lid] = q * (mu * mu - 1.0 / 3.0);
        partial_xx[lid] = q * (omega.x * omega.x - 1.0 / 3.0);
        partial_xz[lid] = q * (omega.x * mu);
    }
    workgroupBarrier();
    if (valid && lid == 0u) {
        // In a fixed order, so a rebuild gives the same bits.
        var a = Spectrum(0.0);
        var b_vertical = Spectrum(0.0);
        var b_sunward = Spectrum(0.0);
        var q_zz = Spectrum(0.0);
        var q_xx = Spectrum(0.0);
        var q_xz = Spectrum(0.0);
        for (var n = 0u; n < n_mu * n_phi; n++) {
            a += partial_mean[n];
            b_vertical += partial_vertical[n];
            b_sunward += partial_sunward[n];
            q_zz += partial_zz[n];
            q_xx += partial_xx[n];
            q_xz += partial_xz[n];
        }
        let k = group.y * MULTIPLE_SCATTERING_LUT_WIDTH + group.x;
        let out = order_slot(layer, target_slot) + ORDER_MOMENTS * k;
        scattering_orders[out] = vec4<f32>(log_for_table(a), 0.0);
        scattering_orders[out + 1u] = vec4<f32>(moment_ratio(a, b_vertical, 1u), 0.0);
        scattering_orders[out + 2u] = vec4<f32>(moment_ratio(a, b_sunward, 2u), 0.0);
        scattering_orders[out + 3u] = vec4<f32>(moment_ratio(a, q_zz, 3u), 0.0);
        scattering_orders[out + 4u] = vec4<f32>(moment_ratio(a, q_xx, 4u), 0.0);
        scattering_orders[out + 5u] = vec4<f32>(moment_ratio(a, q_xz, 5u), 0.0);
        let sum = layer * ORDERS_STRIDE + PSI_SUM + ORDER_MOMENTS * k;
        let read = order_texel(layer, source, k);
        for (var c = 0u; c < ORDER_MOMENTS; c++) {
            if (first) {
                scattering_orders[sum + c] = vec4<f32>(0.0);
            } else {
                scattering_orders[sum + c] += vec4<f32>(read[c], 0.0);
            }
        }
    }
}

/// Moment `c` (1, 2: the dipole's; 3–5: the quadrupole's) over A, clamped to its bound, 0 where
/// A = 0 (`moment_ratio`).
fn moment_ratio(a: Spectrum, b: Spectrum, c: u32) -> Spectrum {
    let bound = select(QUADRUPOLE_RATIO_BOUND, DIPOLE_RATIO_BOUND, c < 3u);
    return select(Spectrum(0.0), clamp(b / max(a, Spectrum(1e-38)), Spectrum(-bound), Spectrum(bound)), a > Spectrum(0.0));
}

var<workgroup> partial_irradiance: array<vec3<f32>, GROUND_IRRADIANCE_DIRECTIONS>;

/// `ground_order`: one workgroup per ground-irradiance texel and layer, one invocation per
/// hemisphere direction. E_n from the order in slot `source` (or the sun's beam, each phase
/// clipped at its forward peak) into ground slot `target_slot`, added to the sum (`first`: the
/// sum starts at it and the light the peaks keep in the beam).
fn ground_order(group: vec3<u32>, lid: u32, source: u32, target_slot: u32, first: bool) {
    forward_peaks_in_beam = source == SUN_SOURCE;
    let k = group.x;
    let layer = group.y;
    let valid = layer < scene.body_count && scene.bodies[layer].has_atmosphere != 0u;
    if (valid) {
        let rb = scene.bodies[layer].atmosphere.bottom_radius;
        let x = Position(0.0, 0.0, inside_shell(rb, rb, scene.bodies[layer].atmosphere.top_radius));
        let mu_s = 2.0 * (f32(k) + 0.5) / f32(GROUND_IRRADIANCE_SIZE) - 1.0;
        let omega_s = Direction(sqrt(max((1.0 - mu_s) * (1.0 + mu_s), 0.0)), 0.0, mu_s);
        // `hemisphere_directions`: uniform in μ over (0, 1], dω = dμ dφ, the azimuth half-range
        // [0, π] doubled by the solar-plane symmetry.
        let d_mu = 1.0 / f32(GROUND_IRRADIANCE_MU_SAMPLES);
        let d_phi = PI / f32(GROUND_IRRADIANCE_PHI_SAMPLES);
        let i = lid / GROUND_IRRADIANCE_PHI_SAMPLES;
        let j = lid % GROUND_IRRADIANCE_PHI_SAMPLES;
        let mu = (f32(i) + 0.5) * d_mu;
        let sin_theta = sqrt((1.0 - mu) * (1.0 + mu));
        let phi = (f32(j) + 0.5) * d_phi;
        let omega = Direction(sin_theta * cos(phi), sin_theta * sin(phi), mu);
        set_ray_phase_values(layer, 0u, dot(omega, omega_s));
        let l = march_planet_ray(layer, x, omega, omega_s, source).radiance;
        partial_irradiance[lid] = l * (mu * d_mu * d_phi * 2.0);
    }
    workgroupBarrier();
    if (valid && lid == 0u) {
        var e = Spectrum(0.0);
        for (var n = 0u; n < GROUND_IRRADIANCE_DIRECTIONS; n++) {
            e += partial_irradiance[n];
        }
        scattering_orders[ground_slot(layer, target_slot) + k] = vec4<f32>(e, 0.0);
        let sum = layer * ORDERS_STRIDE + GROUND_SUM + k;
        if (first) {
            // E_sky starts with the light the forward peaks keep in the beam: the orders had it
            // with E_0, the renderer lights the ground with the beam's own transmittance
            // (`ScatteringOrders::build`).
            let rb = scene.bodies[layer].atmosphere.bottom_radius;
            let mu_s = 2.0 * (f32(k) + 0.5) / f32(GROUND_IRRADIANCE_SIZE) - 1.0;
            forward_peaks_in_beam = false;
            let peak = forward_peak_light(layer, transmittance_to_top(layer, rb, mu_s), rb, mu_s) * max(mu_s, 0.0);
            scattering_orders[sum] = vec4<f32>(e + peak, 0.0);
        } else {
            scattering_orders[sum] += vec4<f32>(e, 0.0);
        }
    }
}

// L_1: G_2 into slot 0 from the sun and the direct beam on the ground; E_1 into ground slot 1.
@compute @workgroup_size(MS_SPHERE_DIRECTIONS, 1, 1)
fn gather_first_order(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    gather_order(group, lid, SUN_SOURCE, SUN_SOURCE, 0u, true, MS_SPHERE_MU_SAMPLES, MS_SPHERE_PHI_SAMPLES);
}

@compute @workgroup_size(GROUND_IRRADIANCE_DIRECTIONS, 1, 1)
fn ground_first_order(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    ground_order(group, lid, SUN_SOURCE, 1u, true);
}

// Order n ≥ 2 of parity p = n % 2: E_n from G_n (slot p) into ground slot p, then G_{n+1} from
// G_n and E_{n−1} (ground slot 1 − p) into slot 1 − p.
@compute @workgroup_size(GROUND_IRRADIANCE_DIRECTIONS, 1, 1)
fn ground_order_even(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    ground_order(group, lid, 0u, 0u, false);
}

@compute @workgroup_size(GROUND_IRRADIANCE_DIRECTIONS, 1, 1)
fn ground_order_odd(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    ground_order(group, lid, 1u, 1u, false);
}

@compute @workgroup_size(HIGHER_ORDER_DIRECTIONS, 1, 1)
fn gather_order_even(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    gather_order(group, lid, 0u, 1u, 1u, false, HIGHER_ORDER_MU_SAMPLES, HIGHER_ORDER_PHI_SAMPLES);
}

@compute @workgroup_size(HIGHER_ORDER_DIRECTIONS, 1, 1)
fn gather_order_odd(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    gather_order(group, lid, 1u, 0u, 0u, false, HIGHER_ORDER_MU_SAMPLES, HIGHER_ORDER_PHI_SAMPLES);
}

var<workgroup> partial_last: array<vec3<f32>, MULTIPLE_SCATTERING_LUT_WIDTH>;
var<workgroup> partial_before: array<vec3<f32>, MULTIPLE_SCATTERING_LUT_WIDTH>;

/// The tail and the tables after K = `orders` orders (only its parity matters: which slots hold
/// orders K and K + 1): one workgroup per MS LUT row and layer, one invocation per column.
/// ρ = ΣA_{K+1}/ΣA_K over every texel (each invocation sums its column, then one sums the
/// columns in a fixed order); Ψ = ΣA + A_{K+1}/(1 − ρ) with its dipole and quadrupole, and E_sky = ΣE +
/// E_K ρ/(1 − ρ) for the ground texels this workgroup's invocations stand for.
fn finish_orders(group: vec3<u32>, lid: u32, orders: u32) {
    let layer = group.z;
    let valid = layer < scene.body_count && scene.bodies[layer].has_atmosphere != 0u;
    let last = (orders + 1u) % 2u;
    let before = orders % 2u;
    if (valid) {
        var s_last = Spectrum(0.0);
        var s_before = Spectrum(0.0);
        for (var row = 0u; row < MULTIPLE_SCATTERING_LUT_HEIGHT; row++) {
            let k = row * MULTIPLE_SCATTERING_LUT_WIDTH + lid;
            s_last += order_texel(layer, last, k)[0];
            s_before += order_texel(layer, before, k)[0];
        }
        partial_last[lid] = s_last;
        partial_before[lid] = s_before;
    }
    workgroupBarrier();
    if (!valid) {
        return;
    }
    var sum_last = Spectrum(0.0);
    var sum_before = Spectrum(0.0);
    for (var n = 0u; n < MULTIPLE_SCATTERING_LUT_WIDTH; n++) {
        sum_last += partial_last[n];
        sum_before += partial_before[n];
    }
    let rho = min(sum_last / max(sum_before, Spectrum(1e-38)), Spectrum(MAX_ORDER_RATIO));
    let tail = Spectrum(1.0) / (Spectrum(1.0) - rho);
    let k = group.y * MULTIPLE_SCATTERING_LUT_WIDTH + lid;
    let g = order_texel(layer, last, k);
    let sum = layer * ORDERS_STRIDE + PSI_SUM + ORDER_MOMENTS * k;
    let a = scattering_orders[sum].xyz + g[0] * tail;
    let h = MULTIPLE_SCATTERING_LUT_HEIGHT;
    textureStore(multiple_scattering_lut_out, vec2<u32>(lid, group.y), layer, vec4<f32>(log_for_table(a), 1.0));
    for (var c = 1u; c < ORDER_MOMENTS; c++) {
        let b = scattering_orders[sum + c].xyz + g[c] * tail;
        textureStore(multiple_scattering_lut_out, vec2<u32>(lid, group.y + c * h), layer, vec4<f32>(moment_ratio(a, b, c), 1.0));
    }
    for (var e = k; e < GROUND_IRRADIANCE_SIZE; e += ORDER_TEXELS) {
        let e_last = scattering_orders[ground_slot(layer, before) + e].xyz;
        let e_sky = scattering_orders[layer * ORDERS_STRIDE + GROUND_SUM + e].xyz + e_last * rho * tail;
        ground_irradiance_out[layer * GROUND_IRRADIANCE_SIZE + e] = vec4<f32>(e_sky, 0.0);
    }
}

@compute @workgroup_size(MULTIPLE_SCATTERING_LUT_WIDTH, 1, 1)
fn finish_even_orders(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    finish_orders(group, lid, 0u);
}

@compute @workgroup_size(MULTIPLE_SCATTERING_LUT_WIDTH, 1, 1)
fn finish_odd_orders(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    finish_orders(group, lid, 1u);
}
