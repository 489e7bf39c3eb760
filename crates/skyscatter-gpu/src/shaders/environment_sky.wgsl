// Pass: the sky's cube (the source of `record_environment`) from the sky-view LUT, light discs
// excluded: each texel the table's radiance along its centre's direction (`sky_cube` with the
// CPU's `SkyView`).

@compute @workgroup_size(WORKGROUP_SIZE_2D, WORKGROUP_SIZE_2D, 1)
fn build_environment_sky(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = environment_params.size;
    if (id.x >= n || id.y >= n) {
        return;
    }
    let face = environment_params.face + id.z;
    let c = face_direction(face, texel_uv(n, id.xy).x, texel_uv(n, id.xy).y);
    let l = sky_view_table_radiance(world_from_cube(c, environment_params.up_z));
    textureStore(environment_out, id.xy, face, vec4<f32>(l, 1.0));
}
