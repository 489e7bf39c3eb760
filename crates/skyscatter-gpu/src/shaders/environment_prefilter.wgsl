// Pass: one level of the specular cube (`prefiltered_levels`): the source itself at α = 0, GGX
// filtered importance sampling below `broad_alpha`, and the convolution summed over a small
// level of the source above it. The hardware's trilinear, seamless cube filtering stands in for
// the CPU's per-face bilinear reads.

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_environment_prefilter(@builtin(global_invocation_id) id: vec3<u32>) {
    let p = environment_params;
    let xy = vec2<u32>(id.x, id.y + p.row);
    if (xy.x >= p.size || xy.y >= p.size || id.y >= PREFILTER_BAND_ROWS) {
        return;
    }
    let face = p.face + id.z;
    let uv = texel_uv(p.size, xy);
    let n = face_direction(face, uv.x, uv.y);
    var l: Spectrum;
    if (p.alpha <= 0.0) {
        l = textureSampleLevel(environment_cube, cube_sampler, n, 0.0).xyz;
    } else if (p.alpha >= p.broad_alpha) {
        l = ggx_convolution(n, p.alpha, p.broad_level);
    } else {
        l = ggx_importance_sampled(n, p.alpha);
    }
    textureStore(environment_out, xy, face, vec4<f32>(l, 1.0));
}

/// `prefiltered_from_set`: Σ L(l) (n·l) / Σ (n·l) over GGX half vectors of a Hammersley set,
/// each read from the level whose texel matches its share of the lobe (Křivánek & Colbert,
/// without the +1 bias).
fn ggx_importance_sampled(n: Direction, alpha: f32) -> Spectrum {
    let p = environment_params;
    let frame = orthonormal_basis(n);
    let omega_texel = 4.0 * PI / (6.0 * f32(p.source_size * p.source_size));
    var sum = Spectrum(0.0);
    var weight = 0.0;
    for (var k = 0u; k < p.samples; k++) {
        let xi1 = (f32(k) + 0.5) / f32(p.samples);
        let xi2 = radical_inverse(k);
        let phi = 2.0 * PI * xi1;
        let cos_h = sqrt((1.0 - xi2) / (1.0 + (alpha * alpha - 1.0) * xi2));
        let sin_h = sqrt(max(1.0 - cos_h * cos_h, 0.0));
        let h_local = vec3<f32>(sin_h * cos(phi), sin_h * sin(phi), cos_h);
        let l_local = h_local * (2.0 * cos_h) - vec3<f32>(0.0, 0.0, 1.0);
        if (l_local.z > 0.0) {
            let pdf = ggx_d(cos_h, alpha) * 0.25;
            let omega_sample = 1.0 / (f32(p.samples) * pdf);
            let lod = clamp(0.5 * log2(omega_sample / omega_texel), 0.0, f32(p.source_levels - 1u));
            let l = frame[0] * l_local.x + frame[1] * l_local.y + n * l_local.z;
            sum += textureSampleLevel(environment_cube, cube_sampler, l, lod).xyz * l_local.z;
            weight += l_local.z;
        }
    }
    return sum / max(weight, 1e-30);
}

/// `brute_force_ggx` over level `level` of the source: every texel, its solid angle exact.
fn ggx_convolution(n: Direction, alpha: f32, level: u32) -> Spectrum {
    let size = max(environment_params.source_size >> level, 1u);
    var sum = Spectrum(0.0);
    var weight = 0.0;
    for (var face = 0u; face < 6u; face++) {
        for (var j = 0u; j < size; j++) {
            for (var i = 0u; i < size; i++) {
                let uv = texel_uv(size, vec2<u32>(i, j));
                let l = face_direction(face, uv.x, uv.y);
                let n_dot_l = dot(n, l);
                if (n_dot_l > 0.0) {
                    let h = normalize(n + l);
                    let w = ggx_d(dot(n, h), alpha) * n_dot_l * texel_solid_angle(size, vec2<u32>(i, j));
                    sum += textureLoad(environment_in, vec2<u32>(i, j), face, i32(level)).xyz * w;
                    weight += w;
                }
            }
        }
    }
    return sum / max(weight, 1e-30);
}
