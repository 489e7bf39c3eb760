//! Property tests over random valid scenes (CPU renderer) and fuzzing of the scene parsers.
//! Each property prints how many cases it tried; `PROPTEST_CASES` runs more (`scripts/fuzz.sh`),
//! `PROPTEST_RNG_SEED` another seed. A failure prints the shrunk case: add it below as a plain
//! regression test.

#[path = "common/random_scene.rs"]
mod random_scene;

use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use random_scene::{check_pixels, config, error_is_one_line_naming_a_field, scene_spec, Counts, Limits};
use skyscatter::reference::ReferenceSettings;
use skyscatter::render::{CameraRig, Renderer, SkyView};
use skyscatter::scene::{apply_override, RenderPath};
use skyscatter::units::{Direction, Position, Spectrum};
use skyscatter::{presets, Context, Error, Scene};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// A path budget small enough for property tests: the reference mode's estimates are noisy
/// here, but every one must still be finite and ≥ 0.
fn tiny_reference() -> ReferenceSettings {
    ReferenceSettings { batch: 4, min_paths: 4, max_paths: 8, tolerance: 1.0, ..Default::default() }
}

fn fail(e: impl std::fmt::Display) -> TestCaseError {
    TestCaseError::fail(e.to_string())
}

fn finite_non_negative(s: Spectrum) -> bool {
    s.is_finite() && s.min_element() >= 0.0
}

/// A unit vector from a cube sample (the zero vector maps to +z).
fn unit_vector() -> impl Strategy<Value = Direction> {
    [-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64].prop_map(|[x, y, z]| {
        let v = Direction::new(x, y, z);
        if v.length() > 1e-6 {
            v.normalize()
        } else {
            Direction::Z
        }
    })
}

/// A query ray about body 0: from its centre's direction `up` at a height above its surface
/// (0: exactly on it; down to −1 mm, the round-off `Context::snap_to_surface` takes back) into
/// `dir`. Origins deeper in the rock are refused (`Scene::body_enclosing`).
#[derive(Clone, Debug)]
struct Query {
    up: Direction,
    height_m: f64,
    dir: Direction,
}

fn query() -> impl Strategy<Value = Query> {
    let height = prop_oneof![
        1 => Just(0.0),
        1 => Just(-1e-3),
        2 => (-3.0..9.0f64).prop_map(|e| 10f64.powf(e)),
        1 => -1e-3..0.0f64,
    ];
    (unit_vector(), height, unit_vector()).prop_map(|(up, height_m, dir)| Query { up, height_m, dir })
}

/// Random valid scenes on the CPU: every path renders finite, non-negative radiance, the sky
/// view is refused with one line where it cannot apply, and radiance queries from anywhere
/// (inside the planet, on its surface, a million kilometres out) are finite, ≥ 0, with a
/// transmittance in [0, 1].
#[test]
fn cpu_scenes() {
    let counts = Counts::default();
    let limits = Limits { max_width: 8, max_height: 4, reference: true, max_view_steps: 96 };
    let strategy = (scene_spec(limits), proptest::collection::vec(query(), 0..4));
    let mut runner = TestRunner::new(config("cpu_scenes", 24));
    let result = runner.run(&strategy, |(spec, queries)| {
        counts.case();
        let start = Instant::now();
        let scene = match spec.scene() {
            Ok(s) => s,
            Err(e) => {
                counts.refused();
                return error_is_one_line_naming_a_field(&e).map_err(TestCaseError::fail);
            }
        };
        let mut ctx = Context::new(scene).map_err(fail)?;
        ctx.reference = tiny_reference();
        let rig = CameraRig::from_scene(&ctx.scene);
        for path in [RenderPath::Auto, RenderPath::March] {
            ctx.scene.render.path = path;
            let renderer = Renderer::new(&ctx, rig).map_err(fail)?;
            let pixels = renderer.render_rows(0, rig.height, &AtomicBool::new(false)).map_err(fail)?;
            prop_assert_eq!(pixels.len(), (rig.width * rig.height) as usize);
            check_pixels(&pixels, rig.width)
                .map_err(|e| fail(format!("{path:?} path ({}): {e}", renderer.path_name())))?;
        }
        if !SkyView::applies(&ctx, &rig) {
            ctx.scene.render.path = RenderPath::SkyView;
            match Renderer::new(&ctx, rig) {
                Ok(_) => return Err(fail("the sky-view path was accepted where SkyView::applies is false")),
                Err(e) => {
                    error_is_one_line_naming_a_field(&e).map_err(TestCaseError::fail)?;
                    prop_assert!(e.to_string().contains("render.path"), "{}", e);
                }
            }
        }
        let body = &ctx.scene.bodies[0];
        for q in &queries {
            let origin = body.centre_m + q.up * (body.radius_m + q.height_m);
            for o in [origin, ctx.snap_to_surface(origin)] {
                if ctx.scene.body_enclosing(o).is_some() {
                    // Inside another body (a moon), or round-off past the 1 mm: refused there.
                    continue;
                }
                let s = ctx.radiance(o, q.dir);
                prop_assert!(
                    finite_non_negative(s.diffuse) && finite_non_negative(s.sun),
                    "radiance from {:?} along {:?}: {:?}",
                    o,
                    q.dir,
                    s
                );
                prop_assert!(
                    finite_non_negative(s.transmittance) && s.transmittance.max_element() <= 1.0,
                    "transmittance from {:?} along {:?}: {:?}",
                    o,
                    q.dir,
                    s.transmittance
                );
            }
        }
        counts.time(start, &(&spec, &queries));
        Ok(())
    });
    counts.finish("cpu_scenes", "scenes", result);
}

// ---------------------------------------------------------------------------------------------
// Parser fuzzing: no input may panic; every error is one line.

/// Parse, and where that succeeds validate; where that succeeds too, the scene must render a
/// tiny picture finite and ≥ 0: validation is the promise that the physics can take the scene.
fn parse_validate_render(
    scene: Result<Scene, Error>,
    render_valid: bool,
    counts: &Counts,
) -> Result<(), TestCaseError> {
    let scene = match scene.and_then(|s| s.validate().map(|()| s)) {
        Ok(s) => s,
        Err(e) => {
            counts.refused();
            let text = e.to_string();
            prop_assert!(!text.contains('\n'), "error spans several lines: {:?}", text);
            return Ok(());
        }
    };
    if render_valid {
        render_tiny(scene)?;
    }
    Ok(())
}

/// A 2×1 picture of `scene` on the automatic path.
fn render_tiny(mut scene: Scene) -> Result<(), TestCaseError> {
    scene.camera.width = 2;
    scene.camera.height = 1;
    scene.render.view_steps = scene.render.view_steps.min(16);
    let mut ctx = Context::new(scene).map_err(fail)?;
    ctx.reference = tiny_reference();
    let rig = CameraRig::from_scene(&ctx.scene);
    let renderer = match Renderer::new(&ctx, rig) {
        Ok(r) => r,
        // A forced sky-view path where it cannot apply: a user error, one line.
        Err(e) => return error_is_one_line_naming_a_field(&e).map_err(TestCaseError::fail),
    };
    let pixels = renderer.render_rows(0, rig.height, &AtomicBool::new(false)).map_err(fail)?;
    check_pixels(&pixels, rig.width).map_err(TestCaseError::fail)
}

/// TOML-looking text from the scene schema's own words, so that the parser gets past the first
/// line more often than with arbitrary text.
fn toml_soup() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        Just("name = \"x\"\n".to_string()),
        Just("wavelengths_nm = [680.0, 550.0, 440.0]\n".to_string()),
        Just("[[bodies]]\n".to_string()),
        Just("[[suns]]\n".to_string()),
        Just("[camera]\n".to_string()),
        Just("[render]\n".to_string()),
        Just("[observer]\n".to_string()),
        Just("[bodies.atmosphere]\n".to_string()),
        Just("[[bodies.atmosphere.constituents]]\n".to_string()),
        Just("radius_m = ".to_string()),
        Just("top_radius_m = ".to_string()),
        Just("density = { type = \"exponential\", scale_height_m = ".to_string()),
        Just("phase = { type = \"henyey-greenstein\", g = [".to_string()),
        Just("width = ".to_string()),
        Just("fov_deg = ".to_string()),
        Just("multiple_scattering = ".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e999".to_string()),
        Just("18446744073709551616".to_string()),
        Just("-9223372036854775808".to_string()),
        Just("0".to_string()),
        Just("\"lut\"".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just("{".to_string()),
        Just("}".to_string()),
        Just(",".to_string()),
        Just("=".to_string()),
        Just("\n".to_string()),
        Just("\"\"\"".to_string()),
        Just("é€😀\u{0}".to_string()),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        "[a-z_.\\[\\]]{1,12}",
    ];
    proptest::collection::vec(token, 0..40).prop_map(|t| t.concat())
}

#[test]
fn scene_from_arbitrary_text() {
    let counts = Counts::default();
    let strategy = prop_oneof![any::<String>(), "\\PC{0,200}", toml_soup()];
    let mut runner = TestRunner::new(config("scene_from_arbitrary_text", 2000));
    let result = runner.run(&strategy, |text| {
        counts.case();
        let start = Instant::now();
        parse_validate_render(Scene::from_toml(&text, "fuzz.toml"), true, &counts)?;
        counts.time(start, &text);
        Ok(())
    });
    counts.finish("scene_from_arbitrary_text", "texts", result);
}

/// Numbers a scene file could hold that a formula may not survive.
fn nasty_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("+inf".to_string()),
        Just("-inf".to_string()),
        Just("0".to_string()),
        Just("-0.0".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("5e-324".to_string()),
        Just("1e-300".to_string()),
        Just("9223372036854775807".to_string()),
        Just("-9223372036854775808".to_string()),
        Just("4294967296".to_string()),
        Just("1e20".to_string()),
        Just("1e12".to_string()),
        any::<f64>().prop_map(|x| format!("{x:?}").replace("NaN", "nan").replace("inf", "inf")),
        any::<i64>().prop_map(|x| x.to_string()),
        (-1e3..1e3f64).prop_map(|x| format!("{x:?}")),
    ]
}

/// A value of some other type, or broken syntax.
fn wrong_value() -> impl Strategy<Value = String> {
    prop_oneof![
        nasty_number(),
        Just("\"text\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
        Just("[1, 2]".to_string()),
        Just("[1, 2, 3, 4]".to_string()),
        Just("[\"a\", \"b\", \"c\"]".to_string()),
        Just("{}".to_string()),
        Just("{ type = \"nope\" }".to_string()),
        Just("1979-05-27T07:32:00Z".to_string()),
        Just("[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[".to_string()),
        (1usize..3000).prop_map(|n| "[".repeat(n) + &"]".repeat(n)),
        (1usize..3000).prop_map(|n| "{a=".repeat(n) + "1" + &"}".repeat(n)),
        Just("".to_string()),
        "\\PC{0,20}",
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    /// Replace the character at this position (modulo the length) by another.
    Replace(usize, char),
    /// Cut the text at this position.
    Truncate(usize),
    /// Insert junk at this position.
    Insert(usize, String),
    /// Replace the value of the n-th `key = value` line.
    Value(usize, String),
    /// Replace the n-th number in the text.
    Number(usize, String),
    /// Delete the n-th line.
    DeleteLine(usize),
    /// Repeat the n-th line.
    DuplicateLine(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => (any::<usize>(), any::<char>()).prop_map(|(i, c)| Mutation::Replace(i, c)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => (any::<usize>(), wrong_value()).prop_map(|(i, s)| Mutation::Insert(i, s)),
        3 => (any::<usize>(), wrong_value()).prop_map(|(i, s)| Mutation::Value(i, s)),
        3 => (any::<usize>(), nasty_number()).prop_map(|(i, s)| Mutation::Number(i, s)),
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
    ]
}

/// The char boundary at or before byte `i` (modulo the length + 1).
fn boundary(text: &str, i: usize) -> usize {
    let mut i = i % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply_mutation(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match m {
        Mutation::Replace(i, c) => {
            let at = boundary(text, *i);
            let mut s = text.to_string();
            if let Some(old) = s[at..].chars().next() {
                s.replace_range(at..at + old.len_utf8(), &c.to_string());
            }
            s
        }
        Mutation::Truncate(i) => text[..boundary(text, *i)].to_string(),
        Mutation::Insert(i, junk) => {
            let at = boundary(text, *i);
            format!("{}{junk}{}", &text[..at], &text[at..])
        }
        Mutation::Value(n, v) => {
            let assignments: Vec<usize> = (0..lines.len()).filter(|&k| lines[k].contains(" = ")).collect();
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            if let Some(&k) = assignments.get(n % assignments.len().max(1)) {
                let key = lines[k].split(" = ").next().unwrap_or("");
                out[k] = format!("{key} = {v}");
            }
            out.join("\n")
        }
        Mutation::Number(n, v) => {
            // Spans of number-looking runs: digits with their sign, point and exponent.
            let bytes = text.as_bytes();
            let mut spans = Vec::new();
            let mut k = 0;
            while k < bytes.len() {
                if bytes[k].is_ascii_digit() {
                    let mut start = k;
                    if start > 0 && bytes[start - 1] == b'-' {
                        start -= 1;
                    }
                    while k < bytes.len() && (bytes[k].is_ascii_alphanumeric() || b".-+".contains(&bytes[k])) {
                        k += 1;
                    }
                    spans.push((start, k));
                } else {
                    k += 1;
                }
            }
            match spans.get(n % spans.len().max(1)) {
                Some(&(a, b)) => format!("{}{v}{}", &text[..a], &text[b..]),
                None => text.to_string(),
            }
        }
        Mutation::DeleteLine(n) => {
            let mut out: Vec<&str> = lines.clone();
            if !out.is_empty() {
                out.remove(n % out.len());
            }
            out.join("\n")
        }
        Mutation::DuplicateLine(n) => {
            let mut out: Vec<&str> = lines.clone();
            if !out.is_empty() {
                let k = n % out.len();
                out.insert(k, lines[k]);
            }
            out.join("\n")
        }
    }
}

/// Every preset with a few mutations: the parser and the validation must stand anything, and
/// whatever validates must render.
#[test]
fn mutated_preset_toml() {
    let counts = Counts::default();
    let strategy = (0..presets::PRESETS.len(), proptest::collection::vec(mutation(), 1..4));
    let mut runner = TestRunner::new(config("mutated_preset_toml", 200));
    let result = runner.run(&strategy, |(preset, mutations)| {
        counts.case();
        let start = Instant::now();
        let (name, text) = presets::PRESETS[preset];
        let mut text = text.to_string();
        for m in &mutations {
            text = apply_mutation(&text, m);
        }
        parse_validate_render(Scene::from_toml(&text, name), true, &counts).map_err(|e| {
            let original: Vec<&str> = presets::PRESETS[preset].1.lines().collect();
            let changed: Vec<&str> = text.lines().filter(|l| !original.contains(l)).collect();
            fail(format!("{e}; changed lines: {changed:?}"))
        })?;
        counts.time(start, &(preset, &mutations));
        Ok(())
    });
    counts.finish("mutated_preset_toml", "mutated presets", result);
}

/// Every leaf path of a TOML document, in `--set` syntax (`bodies[0].atmosphere.top_radius_m`).
fn leaf_paths(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaf_paths(v, &p, out);
            }
        }
        toml::Value::Array(a) if a.iter().any(|x| x.is_table()) => {
            for (i, v) in a.iter().enumerate() {
                leaf_paths(v, &format!("{prefix}[{i}]"), out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// A `--set` path: one of the preset's own fields (so that values reach the validation), or
/// arbitrary syntax.
fn override_path() -> impl Strategy<Value = Result<usize, String>> {
    prop_oneof![
        4 => any::<usize>().prop_map(Ok),
        1 => prop_oneof![
            Just("a.b[3]".to_string()),
            Just("[[".to_string()),
            Just("]]".to_string()),
            Just("bodies[99999999999999999999]".to_string()),
            Just("bodies[99999999999999999999].radius_m".to_string()),
            Just("bodies[-1].radius_m".to_string()),
            Just("bodies[0][0]".to_string()),
            Just("suns[0].elevation_deg.x".to_string()),
            Just("camera..width".to_string()),
            Just("".to_string()),
            Just(".".to_string()),
            Just("=".to_string()),
            Just("ü.ñ[0].😀".to_string()),
            Just("bodies[0].atmosphere.constituents[0].density".to_string()),
            Just("bodies[0].atmosphere".to_string()),
            Just("bodies".to_string()),
            Just("suns".to_string()),
            "[a-z_.\\[\\]0-9=]{0,30}",
            "\\PC{0,30}",
        ]
        .prop_map(Err),
    ]
}

/// `apply_override` with arbitrary paths and values on every preset, then the validation and,
/// where valid, a render.
#[test]
fn arbitrary_overrides() {
    let counts = Counts::default();
    let assignment = (override_path(), wrong_value());
    let strategy = (0..presets::PRESETS.len(), proptest::collection::vec(assignment, 1..4));
    let mut runner = TestRunner::new(config("arbitrary_overrides", 300));
    let result = runner.run(&strategy, |(preset, assignments)| {
        counts.case();
        let start = Instant::now();
        let name = presets::PRESETS[preset].0;
        let mut doc = presets::document(name).map_err(fail)?;
        let mut paths = Vec::new();
        leaf_paths(&doc, "", &mut paths);
        for (path, value) in &assignments {
            let path = match path {
                Ok(n) => paths[n % paths.len()].clone(),
                Err(p) => p.clone(),
            };
            if let Err(e) = apply_override(&mut doc, &format!("{path}={value}")) {
                counts.refused();
                let text = e.to_string();
                prop_assert!(!text.contains('\n'), "error spans several lines: {:?}", text);
                return Ok(());
            }
        }
        parse_validate_render(Scene::from_value(doc, name), true, &counts)?;
        counts.time(start, &(preset, &assignments));
        Ok(())
    });
    counts.finish("arbitrary_overrides", "override sets", result);
}

// ---------------------------------------------------------------------------------------------
// Regression tests: shrunk cases found by the properties above.

/// A preset with `--set` assignments, validated, with the tiny reference budget.
fn regression_context(preset: &str, assignments: &[&str]) -> Context {
    let mut doc = presets::document(preset).unwrap();
    for a in assignments {
        apply_override(&mut doc, a).unwrap();
    }
    let mut ctx = Context::new(Scene::from_value(doc, preset).unwrap()).unwrap();
    ctx.reference = tiny_reference();
    ctx
}

/// The reference mode's path tracer in air of ozone alone: a collision where σ_s = 0 took the
/// phase mixture Σ σ_s,k P_k / σ_s = 0/0 and returned NaN.
#[test]
fn reference_mode_in_a_pure_absorber_is_finite() {
    let ctx = regression_context(
        "earth",
        &[
            // The sun overhead at the antipode, where the ray starts.
            "suns[0].elevation_deg=-90.0",
            "suns[0].azimuth_deg=0.0",
            "bodies[0].atmosphere.constituents[0].strength=0.0",
            "bodies[0].atmosphere.constituents[1].strength=0.0",
            "render.multiple_scattering=reference",
        ],
    );
    // Enough paths that some scatter after an ozone collision whatever the random stream.
    let ctx = Context {
        reference: ReferenceSettings { batch: 256, min_paths: 256, max_paths: 256, ..tiny_reference() },
        ..ctx
    };
    let s = ctx
        .radiance(Position::new(0.0, 0.0, -6_360_001.0), Direction::new(0.9870092651629957, -0.16066334517369865, 0.0));
    assert!(s.diffuse.is_finite() && s.diffuse.min_element() >= 0.0, "{s:?}");
}

/// The first line of an error, checked to be the only one and to name `field`.
fn refusal(scene: Result<Scene, Error>, field: &str) -> String {
    let e = scene.and_then(|s| s.validate()).expect_err("the scene must be refused");
    random_scene::error_is_one_line_naming_a_field(&e).unwrap();
    let text = e.to_string();
    assert!(text.contains(field), "{text}");
    text
}

/// `view_azimuth_deg = nan` was accepted and drew NaN pixels.
#[test]
fn a_nan_view_azimuth_is_refused() {
    let text = presets::text("aircraft").unwrap().replace("view_azimuth_deg = 40.0", "view_azimuth_deg = nan");
    assert!(text.contains("nan"));
    refusal(Scene::from_toml(&text, "aircraft"), "camera.view_azimuth_deg");
}

/// A camera at Earth's centre was accepted, and the surface "hit" at t = 0 there had no normal:
/// NaN pixels.
#[test]
fn a_camera_inside_a_body_is_refused() {
    let text = presets::text("lunar-eclipse").unwrap().replace("position_m = [-367334000.0", "position_m = [0.0");
    let message = refusal(Scene::from_toml(&text, "lunar-eclipse"), "camera.position_m");
    assert!(message.contains("bodies[0] (earth)"), "{message}");
    // On the surface, and within the 1 mm the surface snapping allows, is outside.
    let mut ctx = regression_context("earth", &["observer.altitude_m=0.0"]);
    ctx.scene.camera.position_m = Some(Position::new(0.0, 0.0, 6_360_000.0 - 0.5e-3));
    ctx.scene.camera.look_at_m = Some(Position::new(1.0, 0.0, 6_360_000.0));
    ctx.scene.validate().unwrap();
}

/// An absolute camera looking along ±y with `up` along y has neither the hint nor y to build its
/// frame from; any other axis must do.
#[test]
fn a_camera_whose_up_is_its_view_still_has_a_frame() {
    let mut ctx = regression_context("earth", &["camera.width=4", "camera.height=2"]);
    ctx.scene.camera.position_m = Some(Position::new(0.0, 0.0, 6_361_000.0));
    ctx.scene.camera.look_at_m = Some(Position::new(0.0, 1000.0, 6_361_000.0));
    ctx.scene.camera.up = Some(Direction::new(0.0, 1e-200, 0.0));
    ctx.scene.validate().unwrap();
    let rig = CameraRig::from_scene(&ctx.scene);
    for axis in [rig.forward, rig.right, rig.up] {
        assert!(axis.is_finite() && (axis.length() - 1.0).abs() < 1e-12, "{rig:?}");
    }
    assert!(rig.forward.dot(rig.right).abs() < 1e-12 && rig.forward.dot(rig.up).abs() < 1e-12, "{rig:?}");
    let pixels = Renderer::new(&ctx, rig).unwrap().render_rows(0, 2, &AtomicBool::new(false)).unwrap();
    check_pixels(&pixels, 4).unwrap();
}

/// Lengths past `MAX_DISTANCE_M` square to infinity in the ray–sphere tests; NaN in every field
/// the validation did not look at.
#[test]
fn unbounded_and_nan_fields_are_refused() {
    for (assignment, field) in [
        ("bodies[0].radius_m=1e300", "bodies[0].radius_m"),
        ("bodies[0].centre_m=[0.0, 1e300, 0.0]", "bodies[0].centre_m"),
        ("bodies[0].atmosphere.top_radius_m=1e300", "bodies[0].atmosphere.top_radius_m"),
        ("observer.altitude_m=1e300", "observer.altitude_m"),
        ("camera.exposure_ev=1e4", "camera.exposure_ev"),
        ("camera.view_azimuth_deg=nan", "camera.view_azimuth_deg"),
        ("bodies[0].atmosphere.refraction.scale_height_m=inf", "refraction.scale_height_m"),
        ("bodies[0].atmosphere.approximate_multiple_scattering.gain=nan", "approximate_multiple_scattering.gain"),
        ("bodies[0].atmosphere.approximate_multiple_scattering.light_tint=2.0", "light_tint"),
        ("bodies[0].atmosphere.constituents[2].density.bottom_m=-inf", "constituents[2].density.bottom_m"),
        ("bodies[0].atmosphere.constituents[2].density.top_m=inf", "constituents[2].density.top_m"),
        ("camera.up=[0.0, 0.0, 0.0]", "camera.up"),
    ] {
        // A preset whose loading converts no optical depth: that conversion runs before the
        // validation and would report a bad radius as an optical depth it cannot reach.
        let mut doc = presets::document("lunar-eclipse").unwrap();
        apply_override(&mut doc, assignment).unwrap();
        refusal(Scene::from_value(doc, "lunar-eclipse"), field);
    }
}

/// A sun disc of any angular radius in (0, 10°] carries its irradiance: radiance × solid angle
/// = E. Taken as 2π(1 − cos α), the solid angle of a 1e-6° sun came out 27–46 % off, and 0 below
/// about 1e-7°.
#[test]
fn sun_discs_carry_their_irradiance() {
    let counts = Counts::default();
    // A sun as the renderer builds it; only its size and irradiance change below.
    let base = Context::new(presets::scene("earth").unwrap()).unwrap().lights[0].clone();
    let mut runner = TestRunner::new(config("sun_discs_carry_their_irradiance", 2000));
    let result = runner.run(&(-12.0..1.0f64), |log_deg| {
        counts.case();
        let alpha = 10f64.powf(log_deg).min(10.0).to_radians();
        let light = skyscatter::scattering::LightSource {
            angular_radius: alpha,
            irradiance: Spectrum::new(1.0, 2.0, 3.0),
            ..base.clone()
        };
        // The cap's solid angle 2π(1 − cos α) by the series of 1 − cos α to α¹⁰: the next term,
        // α¹²/12!, is below 1e-16 of the sum for α ≤ 10°.
        let a2 = alpha * alpha;
        let series = a2 * (0.5 - a2 * (1.0 / 24.0 - a2 * (1.0 / 720.0 - a2 * (1.0 / 40320.0 - a2 / 3628800.0))));
        let e = light.disc_radiance() * (2.0 * std::f64::consts::PI * series);
        prop_assert!(
            ((e - light.irradiance) / light.irradiance).abs().max_element() < 1e-12,
            "α = {} rad: {:?}",
            alpha,
            e
        );
        Ok(())
    });
    counts.finish("sun_discs_carry_their_irradiance", "radii", result);
}

/// A 1 m atmosphere: the tables kept their sample points 1 m inside the shell with
/// `clamp(rb + 1, rt − 1)`, which panics (min > max) for a shell thinner than 2 m.
#[test]
fn a_one_metre_atmosphere_builds_its_tables_and_renders() {
    for assignments in [
        ["bodies[0].radius_m=1000.0", "bodies[0].atmosphere.top_radius_m=1001.0"],
        ["bodies[0].radius_m=6360000.0", "bodies[0].atmosphere.top_radius_m=6360000.5"],
    ] {
        let mut all =
            vec!["observer.altitude_m=0.0", "camera.width=2", "camera.height=2", "suns[0].elevation_deg=30.0"];
        all.extend(assignments);
        let mut ctx = regression_context("earth", &all);
        let rig = CameraRig::from_scene(&ctx.scene);
        for path in [RenderPath::Auto, RenderPath::March] {
            ctx.scene.render.path = path;
            let pixels = Renderer::new(&ctx, rig).unwrap().render_rows(0, 2, &AtomicBool::new(false)).unwrap();
            check_pixels(&pixels, 2).unwrap_or_else(|e| panic!("{assignments:?} {path:?}: {e}"));
        }
        let tables = ctx.tables[0].as_ref().unwrap();
        assert!(tables.ground_irradiance.iter().all(|e| e.is_finite() && e.min_element() >= 0.0));
    }
}

// ---------------------------------------------------------------------------------------------
// Disc rectangles: the pixels a pass draws a light's disc over.

/// A camera of any model, size, field and orientation.
fn camera_rig() -> impl Strategy<Value = CameraRig> {
    use skyscatter::scene::CameraModel;
    let model = prop_oneof![Just(CameraModel::Perspective), Just(CameraModel::Fisheye), Just(CameraModel::Equirect)];
    (model, 8..72u32, 8..48u32, 0.05..1.0f64, unit_vector(), unit_vector()).prop_map(
        |(model, width, height, fov_share, forward, hint)| {
            // Perspective up to 170°, fisheye up to a full 360°.
            let fov = match model {
                CameraModel::Perspective => (5.0 + 165.0 * fov_share).to_radians(),
                _ => (20.0 + 340.0 * fov_share).to_radians(),
            };
            let right = [hint, Direction::X, Direction::Y]
                .into_iter()
                .map(|a| forward.cross(a))
                .find(|r| r.length() > 1e-3)
                .unwrap()
                .normalize();
            let up = right.cross(forward);
            CameraRig { model, width, height, position: Position::ZERO, forward, right, up, fov }
        },
    )
}

/// `CameraRig::pixels_within` holds every pixel whose ray lies inside the cone, for cones
/// anywhere (near the view, behind it, at an equirect's pole or seam) and of any size up to
/// 20°: the display pass draws the suns' discs only there, so a pixel outside would lose its
/// disc.
#[test]
fn a_disc_rectangle_holds_every_pixel_of_its_cone() {
    let counts = Counts::default();
    let near_view = (unit_vector(), 0.0..1.5f64);
    let strategy = (camera_rig(), near_view, 1e-4..0.35f64);
    let mut runner = TestRunner::new(config("a_disc_rectangle_holds_every_pixel_of_its_cone", 512));
    let result = runner.run(&strategy, |(rig, (offset, spread), radius)| {
        counts.case();
        let start = Instant::now();
        // Half the cones about the view direction, where discs are seen.
        let dir = (rig.forward + offset * spread).normalize();
        let rect = rig.pixels_within(dir, radius);
        for j in 0..rig.height {
            for i in 0..rig.width {
                let Some(ray) = rig.ray(i, j) else { continue };
                if ray.dot(dir).clamp(-1.0, 1.0).acos() < radius {
                    prop_assert!(
                        rect.is_some_and(|r| r.contains(i, j)),
                        "pixel ({}, {}) looks into the cone but the rectangle is {:?}",
                        i,
                        j,
                        rect
                    );
                }
            }
        }
        counts.time(start, &(rig.model, rig.fov, dir, radius));
        Ok(())
    });
    counts.finish("a_disc_rectangle_holds_every_pixel_of_its_cone", "cones", result);
}

/// The rectangle is worth drawing: a cone of 0.3° (the sun's disc, 0.27°, with a margin) in a
/// 1280×720 view 60° wide is a box of a few hundred pixels, not the frame; a cone behind the
/// camera has none.
#[test]
fn a_small_disc_in_view_is_a_small_rectangle() {
    let mut scene = presets::scene("earth").unwrap();
    scene.camera.view_azimuth_deg = 0.0;
    scene.camera.view_elevation_deg = scene.suns[0].elevation_deg + 5.0;
    let rig = CameraRig::from_scene(&scene);
    let sun = scene.resolved_suns()[0].direction;
    let radius = 0.3f64.to_radians();
    let rect = rig.pixels_within(sun, radius).expect("the sun is in view");
    // The field is 60° across 1280 px, so the cone is 2 × 0.3° × 21.3 px/° ≈ 13 px across;
    // with the 2 px margins and the rounding outward about 18.
    let (w, h) = (rect.x1 - rect.x0, rect.y1 - rect.y0);
    assert!((13..=20).contains(&w) && (13..=20).contains(&h), "{rect:?}");
    let (x, y) = rig.point_of(sun).unwrap();
    assert!(rect.contains(x as u32, y as u32), "{rect:?} misses the disc's centre ({x}, {y})");
    assert_eq!(rig.pixels_within(-rig.forward, radius), None);
}
