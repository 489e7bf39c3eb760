// Pass: diffuse radiance along given rays (`skyscatter radiance`), one invocation per ray.

@compute @workgroup_size(WORKGROUP_SIZE_1D, 1, 1)
fn radiance_rays(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= scene.ray_count) {
        return;
    }
    let ray = rays[id.x];
    radiance_out[id.x] = vec4<f32>(radiance(ray.origin.xyz, ray.direction.xyz).diffuse, 0.0);
}
