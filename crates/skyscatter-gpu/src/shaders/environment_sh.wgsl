// Pass: the sky's l ≤ 2 spherical harmonics (`ShRadiance::project` of the cube's texels), from
// one small level of the source cube: one workgroup, each invocation a share of the texels, then
// a sum over the workgroup.

var<workgroup> partial: array<array<vec3<f32>, 9>, WORKGROUP_SIZE_1D>;

@compute @workgroup_size(WORKGROUP_SIZE_1D, 1, 1)
fn build_environment_sh(@builtin(local_invocation_index) t: u32) {
    let level = environment_params.broad_level;
    let n = max(environment_params.source_size >> level, 1u);
    var acc: array<vec3<f32>, 9>;
    for (var k = t; k < 6u * n * n; k += WORKGROUP_SIZE_1D) {
        let face = k / (n * n);
        let xy = vec2<u32>(k % n, (k / n) % n);
        let uv = texel_uv(n, xy);
        let c = face_direction(face, uv.x, uv.y);
        // In the observer's frame, as `light` reports it.
        let y = sh_basis(world_from_cube(c, environment_params.up_z));
        let l = textureLoad(environment_in, xy, face, i32(level)).xyz * texel_solid_angle(n, xy);
        for (var i = 0u; i < 9u; i++) {
            acc[i] += l * y[i];
        }
    }
    partial[t] = acc;
    workgroupBarrier();
    if (t == 0u) {
        for (var i = 0u; i < 9u; i++) {
            var s = vec3<f32>(0.0);
            for (var j = 0u; j < WORKGROUP_SIZE_1D; j++) {
                s += partial[j][i];
            }
            sh_out[i] = vec4<f32>(s, 0.0);
        }
    }
}
