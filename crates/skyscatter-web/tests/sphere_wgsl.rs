//! The lit sphere's shader, assembled as the viewer assembles it, parses and validates (the
//! browser tests then compile it in Chrome).

#[test]
fn the_lit_sphere_shader_validates() {
    let mut source = skyscatter_web::SPHERE_PRELUDE.to_string();
    for name in skyscatter_web::SPHERE_MODULES {
        source.push_str(skyscatter_gpu::shaders::module(name).source);
        source.push('\n');
    }
    source.push_str(skyscatter_web::SPHERE_WGSL);
    let module = naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&source)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{e:?}"));
    assert!(module.entry_points.iter().any(|e| e.name == "lit_sphere_fragment"));
}
