// Refraction of sunlight by a planet's air along the actual bent path (mirrors refraction.rs).
// The table is traced on the host in double precision (`RefractionTable::build`) and uploaded
// into `refraction_lut`, one layer per body: sunlight rows (τ_eff per channel, δ) by radius and
// geometric zenith angle, apparent rows (δ in w) by radius and apparent zenith angle, the limb
// row (τ, δ) by impact parameter, the horizon row (Z'_max, Z_max) by radius.
// `atmosphere` is the body index. Method `RefractionTable::f(&self, …)` is `f(atmosphere, …)`.

/// The texel (column j, row i) of body `atmosphere`'s table.
fn refraction_texel(atmosphere: u32, j: u32, i: u32) -> vec4<f32> {
    return textureLoad(refraction_lut, vec2<u32>(j, i), atmosphere, 0);
}

/// Position of x ∈ [0, 1] on n nodes at j/(n − 1): (lower node, fraction to the next).
struct NodePosition {
    i: u32,
    f: f32,
}

fn node_position(x: f32, n: u32) -> NodePosition {
    let p = clamp(x, 0.0, 1.0) * f32(n - 1u);
    let i = min(u32(floor(p)), n - 2u);
    return NodePosition(i, p - f32(i));
}

/// x_r ∈ [0, 1] of radius r: √(r² − R²)/√(R_top² − R²), factored for f32.
fn row_unit(atmosphere: u32, r: Length) -> f32 {
    let a = &scene.bodies[atmosphere].atmosphere;
    let rc = clamp(r, a.bottom_radius, a.top_radius);
    let h = sqrt((a.top_radius - a.bottom_radius) * (a.top_radius + a.bottom_radius));
    return sqrt(max((rc - a.bottom_radius) * (rc + a.bottom_radius), 0.0)) / h;
}

/// c of limb coordinate x.
fn limb_impact_parameter(atmosphere: u32, x: f32) -> Length {
    let rf = &scene.bodies[atmosphere].atmosphere.refraction;
    return rf.rho_ground + (rf.rho_top - rf.rho_ground) * x * x;
}

/// Limb coordinate x of impact parameter c.
fn limb_unit(atmosphere: u32, c: Length) -> f32 {
    let rf = &scene.bodies[atmosphere].atmosphere.refraction;
    return sqrt(clamp((c - rf.rho_ground) / (rf.rho_top - rf.rho_ground), 0.0, 1.0));
}

/// A radius placed between the sunlight rows, with its Z'_max (`RefractionTable::sunlight_row`):
/// what every lookup at that radius shares.
struct SunlightRow {
    i: u32,
    f: f32,
    horizon_zenith_angle: Angle,
}

fn sunlight_row(atmosphere: u32, r: Length) -> SunlightRow {
    let p = node_position(row_unit(atmosphere, r), REFRACTION_LUT_SUNLIGHT_ROWS);
    let z0 = refraction_texel(atmosphere, p.i, REFRACTION_LUT_HORIZON_ROW).x;
    let z1 = refraction_texel(atmosphere, p.i + 1u, REFRACTION_LUT_HORIZON_ROW).x;
    return SunlightRow(p.i, p.f, z0 + p.f * (z1 - z0));
}

/// Z'_max(r): the geometric zenith angle of the lowest sun direction whose light reaches r.
fn horizon_zenith_angle(atmosphere: u32, r: Length) -> Angle {
    return sunlight_row(atmosphere, r).horizon_zenith_angle;
}

/// (τ_eff per channel, δ) at radius r for geometric zenith angle `zenith` ≤ Z'_max(r).
fn sunlight(atmosphere: u32, r: Length, zenith: Angle) -> vec4<f32> {
    return sunlight_on_row(atmosphere, sunlight_row(atmosphere, r), zenith);
}

/// `sunlight` at a radius already placed by `sunlight_row`.
fn sunlight_on_row(atmosphere: u32, row: SunlightRow, zenith: Angle) -> vec4<f32> {
    let pc = node_position(sqrt(max(1.0 - zenith / row.horizon_zenith_angle, 0.0)), REFRACTION_LUT_WIDTH);
    let a = mix(refraction_texel(atmosphere, pc.i, row.i), refraction_texel(atmosphere, pc.i + 1u, row.i), pc.f);
    let b = mix(refraction_texel(atmosphere, pc.i, row.i + 1u), refraction_texel(atmosphere, pc.i + 1u, row.i + 1u), pc.f);
    return mix(a, b, row.f);
}

/// The bending of the ray seen from radius r at apparent zenith angle `zenith`, from the
/// apparent rows.
fn apparent_bending(atmosphere: u32, r: Length, zenith: Angle) -> Angle {
    let p = node_position(row_unit(atmosphere, r), REFRACTION_LUT_SUNLIGHT_ROWS);
    let z0 = refraction_texel(atmosphere, p.i, REFRACTION_LUT_HORIZON_ROW).y;
    let z1 = refraction_texel(atmosphere, p.i + 1u, REFRACTION_LUT_HORIZON_ROW).y;
    let z_max = z0 + p.f * (z1 - z0);
    // Past the grazing ray: the grazing ray's bending (the ray meets the ground; the caller knows).
    let pc = node_position(sqrt(max(1.0 - zenith / z_max, 0.0)), REFRACTION_LUT_WIDTH);
    let row0 = REFRACTION_LUT_APPARENT_ROW0 + p.i;
    let a = mix(refraction_texel(atmosphere, pc.i, row0).w, refraction_texel(atmosphere, pc.i + 1u, row0).w, pc.f);
    let b = mix(refraction_texel(atmosphere, pc.i, row0 + 1u).w, refraction_texel(atmosphere, pc.i + 1u, row0 + 1u).w, pc.f);
    return mix(a, b, p.f);
}

/// (τ per channel, δ) of the limb ray with impact parameter c.
fn limb(atmosphere: u32, c: Length) -> vec4<f32> {
    let p = node_position(limb_unit(atmosphere, c), REFRACTION_LUT_WIDTH);
    return mix(refraction_texel(atmosphere, p.i, REFRACTION_LUT_LIMB_ROW), refraction_texel(atmosphere, p.i + 1u, REFRACTION_LUT_LIMB_ROW), p.f);
}

/// The largest bending of any ray through the shell: the grazing limb ray's.
fn max_bending(atmosphere: u32) -> Angle {
    return refraction_texel(atmosphere, 0u, REFRACTION_LUT_LIMB_ROW).w;
}

/// dδ/dc of the limb ray at c: the slope of the table's segment there.
fn limb_bending_slope(atmosphere: u32, c: Length) -> f32 {
    let p = node_position(limb_unit(atmosphere, c), REFRACTION_LUT_WIDTH);
    let w = f32(REFRACTION_LUT_WIDTH - 1u);
    let c0 = limb_impact_parameter(atmosphere, f32(p.i) / w);
    let c1 = limb_impact_parameter(atmosphere, f32(p.i + 1u) / w);
    let d0 = refraction_texel(atmosphere, p.i, REFRACTION_LUT_LIMB_ROW).w;
    let d1 = refraction_texel(atmosphere, p.i + 1u, REFRACTION_LUT_LIMB_ROW).w;
    return (d1 - d0) / (c1 - c0);
}

/// e^(−τ) per channel of the first three components.
fn transmittance_of(v: vec4<f32>) -> Spectrum {
    return exp(-v.xyz);
}

/// Sunlight reaching radius r inside the shell from a sun whose centre has geometric zenith
/// cosine `mu_s`: the disc's limb-darkened strips, each through its own bent path, above the
/// refracted horizon.
fn refracted_sunlight_inside(atmosphere: u32, limb_darkening: LimbDarkening, r_in: Length, mu_s: Number, alpha_s: Angle) -> Spectrum {
    let a = &scene.bodies[atmosphere].atmosphere;
    let row = sunlight_row(atmosphere, clamp(r_in, a.bottom_radius, a.top_radius));
    let z_max = row.horizon_zenith_angle;
    let z_s = acos(clamp(mu_s, -1.0, 1.0));
    // The two cases are the two sides of one `if`, not an early return: a software GPU skips a
    // block that no lane of a SIMD group enters, but runs the code after a return with the
    // returned lanes masked, so an early return would cost every sunlit point the strips below.
    var sunlight = Spectrum(0.0);
    if (alpha_s <= 0.0 || z_s + alpha_s < z_max - DISC_CENTRE_MARGIN) {
        sunlight = select(Spectrum(0.0), transmittance_of(sunlight_on_row(atmosphere, row, z_s)), z_s <= z_max);
    } else {
        let y_low = max((z_s - z_max) / alpha_s, -1.0);
        if (y_low < 1.0) {
            let t_low = acos(-y_low);
            let mid = 0.5 * (t_low + PI);
            let half = 0.5 * (PI - t_low);
            for (var k = 0u; k < 6u; k++) {
                let node = GAUSS_LEGENDRE_6[k];
                let t = mid + half * node.x;
                let zenith = min(abs(z_s + alpha_s * cos(t)), z_max);
                sunlight += strip_weight(limb_darkening, t) * transmittance_of(sunlight_on_row(atmosphere, row, zenith)) * (node.y * half);
            }
        }
    }
    return sunlight;
}

/// ψ' = asin(c/d) − δ(c) of the limb ray at limb coordinate x seen from distance d.
fn limb_geometric_angle(atmosphere: u32, d: Length, x: f32) -> Angle {
    let c = limb_impact_parameter(atmosphere, x);
    return asin(min(c / d, 1.0)) - limb(atmosphere, c).w;
}

/// The limb coordinate x ∈ [lo, 1] whose ray comes from geometric angle `psi_goal` (Illinois).
fn limb_unit_of_geometric_angle(atmosphere: u32, d: Length, psi_goal: Angle, lo: f32) -> f32 {
    var a = lo;
    var b = 1.0;
    var fa = limb_geometric_angle(atmosphere, d, a) - psi_goal;
    var fb = limb_geometric_angle(atmosphere, d, b) - psi_goal;
    if (fa >= 0.0) {
        return a;
    }
    if (fb <= 0.0) {
        return b;
    }
    var side = 0;
    for (var k = 0u; k < LIMB_ROOT_STEPS; k++) {
        let x = (a * fb - b * fa) / (fb - fa);
        let fx = limb_geometric_angle(atmosphere, d, x) - psi_goal;
        if (fx > 0.0) {
            b = x;
            fb = fx;
            if (side == 1) {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = x;
            fa = fx;
            if (side == -1) {
                fb *= 0.5;
            }
            side = -1;
        }
        if (b - a < 1e-7) {
            break;
        }
    }
    return (a * fb - b * fa) / (fb - fa);
}

/// Sunlight reaching a point at distance d ≥ the shell's top from the planet's centre whose
/// sun's centre is `psi_s` from the nadir: the disc outside the shell's disc plus the images bent
/// through the shell, from both limbs.
fn refracted_sunlight_outside(atmosphere: u32, limb_darkening: LimbDarkening, d_in: Length, psi_s: Angle, alpha_s: Angle) -> Spectrum {
    let rf = &scene.bodies[atmosphere].atmosphere.refraction;
    let d = max(d_in, rf.rho_top);
    let psi_top = asin(min(rf.rho_top / d, 1.0));
    let direct = Spectrum(1.0) - covered_fraction(limb_darkening, alpha_s, psi_top, psi_s);
    let alpha = max(alpha_s, MIN_DISC_RADIUS);
    if (psi_s - alpha >= psi_top) {
        return direct;
    }
    let psi_lowest = limb_geometric_angle(atmosphere, d, 0.0);
    let sin_a = sin(alpha);
    let cos_a = cos(alpha);
    let sin_s = sin(psi_s);
    let cos_s = cos(psi_s);
    var a1 = 0.5 * PI;
    if (sin_s > sin_a) {
        a1 = asin(sin_a / sin_s);
    }
    // 4π sin²(α/2) = 2π(1 − cos α) without the loss of 1 − cos α in f32.
    let half_a = sin(0.5 * alpha);
    let solid_angle = 4.0 * PI * half_a * half_a;
    var ring = Spectrum(0.0);
    for (var side = 0u; side < 2u; side++) {
        for (var kv = 0u; kv < 6u; kv++) {
            let nv = GAUSS_LEGENDRE_6[kv];
            let v = 0.25 * PI * (1.0 + nv.x);
            let d_azimuth = a1 * cos(v) * (0.25 * PI * nv.y);
            let az = select(a1 * sin(v), PI - a1 * sin(v), side == 1u);
            let sin_az = sin(az);
            let cos_az = cos(az);
            let q = sin_a * sin_a - (sin_s * sin_az) * (sin_s * sin_az);
            if (q <= 0.0) {
                continue;
            }
            let big_r = sqrt(cos_s * cos_s + (sin_s * cos_az) * (sin_s * cos_az));
            let psi0 = atan2(sin_s * cos_az, cos_s);
            let w = 2.0 * asin(min(sqrt(q / (2.0 * big_r * (big_r + cos_a))), 1.0));
            let lo = max(psi0 - w, psi_lowest);
            let hi = min(psi0 + w, psi_top);
            if (hi <= lo) {
                continue;
            }
            let mid = 0.5 * (lo + hi);
            let half = 0.5 * (hi - lo);
            let hav_a = sin(0.5 * az) * sin(0.5 * az);
            var line = Spectrum(0.0);
            var x_low = 0.0;
            for (var ku = 0u; ku < 8u; ku++) {
                let nu = GAUSS_LEGENDRE_8[ku];
                let psi_goal = mid + half * nu.x;
                let x = limb_unit_of_geometric_angle(atmosphere, d, psi_goal, x_low);
                x_low = x;
                let c = limb_impact_parameter(atmosphere, x);
                let traced = limb(atmosphere, c);
                let sin_psi = min(c / d, 1.0);
                let cos_psi = sqrt(max((1.0 - sin_psi) * (1.0 + sin_psi), 0.0));
                let psi_c = 1.0 / (d * cos_psi);
                let d_psi = psi_c / (psi_c - limb_bending_slope(atmosphere, c));
                let hs = sin(0.5 * (psi_goal - psi_s));
                let hav = hs * hs + sin(psi_goal) * sin_s * hav_a;
                let gamma = 2.0 * asin(sqrt(clamp(hav, 0.0, 1.0)));
                let radiance = relative_radiance(limb_darkening, alpha, gamma) / solid_angle;
                line += radiance * transmittance_of(traced) * (sin_psi * d_psi * nu.y * half);
            }
            ring += line * (2.0 * d_azimuth);
        }
    }
    return max(direct + ring, Spectrum(0.0));
}

/// Sunlight reaching x (relative to the planet's centre) through an atmosphere with refraction.
fn refracted_light_transmittance(atmosphere: u32, limb_darkening: LimbDarkening, x: Position, omega_s: Direction, alpha_s: Angle) -> Spectrum {
    let d = length(x);
    if (d <= scene.bodies[atmosphere].atmosphere.top_radius) {
        return refracted_sunlight_inside(atmosphere, limb_darkening, d, dot(x, omega_s) / d, alpha_s);
    }
    let nadir = -x / d;
    let psi_s = 2.0 * asin(min(0.5 * length(nadir - omega_s), 1.0));
    return refracted_sunlight_outside(atmosphere, limb_darkening, d, psi_s, alpha_s);
}

/// Where in space the light seen along `dir` from x (relative to the planet's centre) comes
/// from: `dir` turned toward the planet by the bending of its path.
fn geometric_from_apparent_direction(atmosphere: u32, x: Position, dir: Direction) -> Direction {
    let a = &scene.bodies[atmosphere].atmosphere;
    let d = length(x);
    var delta = 0.0;
    if (d <= a.top_radius) {
        let z = acos(clamp(dot(x, dir) / d, -1.0, 1.0));
        delta = apparent_bending(atmosphere, max(d, a.bottom_radius), z);
    } else {
        let t_ca = -dot(x, dir);
        let c = length(x + dir * t_ca);
        if (t_ca > 0.0 && c < a.refraction.rho_top && c >= a.refraction.rho_ground) {
            delta = limb(atmosphere, c).w;
        }
    }
    if (delta <= 0.0) {
        return dir;
    }
    var toward = -x - dir * dot(-x, dir);
    let lt = length(toward);
    toward = select(Direction(0.0), toward / lt, lt > 0.0);
    return normalize(dir * cos(delta) + toward * sin(delta));
}

/// `ApparentDisc::radiance` for the sky-view frame's disc of light l: the disc's radiance
/// along `dir`, the offset from its apparent centre stretched along the vertical back to
/// geometric angles; sin γ from the chord c, |c| √(1 − |c|²/4), so a pixel pays no
/// trigonometry. The uniforms are read in place, the coefficients with constant indices (Horner
/// unrolled): software GPUs copy a struct passed by value, and index a copied array through memory,
/// per pixel.
fn sky_view_disc_radiance(l: u32, dir: Direction) -> Spectrum {
    let centre = scene.sky_view.discs[l].centre;
    let vertical = scene.sky_view.discs[l].vertical;
    let d = dir - centre.xyz;
    let c = d + vertical.xyz * (dot(d, vertical.xyz) * (vertical.w - 1.0));
    let c2 = dot(c, c);
    let s = sqrt(max(c2 * (1.0 - 0.25 * c2), 0.0)) / centre.w;
    // c² < 2: the near hemisphere, where sin γ grows with γ.
    let inside = s < 1.0 && c2 < 2.0;
    let mu = sqrt(max(1.0 - s * s, 0.0));
    let a = &scene.lights[l].limb_darkening.coefficients;
    let i = ((((a[5].xyz * mu + a[4].xyz) * mu + a[3].xyz) * mu + a[2].xyz) * mu + a[1].xyz) * mu + a[0].xyz;
    return select(Spectrum(0.0), scene.sky_view.discs[l].centre_radiance.xyz * i, inside);
}
