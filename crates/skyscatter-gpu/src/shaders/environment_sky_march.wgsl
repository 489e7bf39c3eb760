// Pass: the sky's cube by the brute-force march where the frame has no sky-view LUT (space
// views, several bodies), light discs excluded.

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_environment_sky_march(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = environment_params.size;
    if (id.x >= n || id.y >= n) {
        return;
    }
    let face = environment_params.face + id.z;
    let c = face_direction(face, texel_uv(n, id.xy).x, texel_uv(n, id.xy).y);
    let s = radiance(Position(0.0), world_from_cube(c, environment_params.up_z));
    textureStore(environment_out, id.xy, face, vec4<f32>(s.diffuse, 1.0));
}
