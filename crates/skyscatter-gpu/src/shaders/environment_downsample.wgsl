// Pass: the next level of the source cube, the 2 × 2 box average (`Cube::downsample`).

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_environment_downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = environment_params.size;
    if (id.x >= n || id.y >= n) {
        return;
    }
    let face = environment_params.face + id.z;
    let src = 2u * id.xy;
    let l = textureLoad(environment_in, src, face, 0) + textureLoad(environment_in, src + vec2<u32>(1u, 0u), face, 0)
        + textureLoad(environment_in, src + vec2<u32>(0u, 1u), face, 0)
        + textureLoad(environment_in, src + vec2<u32>(1u, 1u), face, 0);
    textureStore(environment_out, id.xy, face, vec4<f32>(0.25 * l.xyz, 1.0));
}
