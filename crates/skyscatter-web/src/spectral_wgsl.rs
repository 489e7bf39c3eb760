//! The WGSL of the spectral accumulation (`spectral.wgsl`), behind a `const` block written from
//! the core's values, so that the shader converts XYZ to sRGB with exactly the matrix of
//! `skyscatter::spectrum::srgb_from_xyz` and no number is spelled twice.

use skyscatter::spectrum::XYZ_TO_SRGB;

/// The largest finite half float: the radiance texture's format holds no more.
pub const HALF_MAX: f32 = 65504.0;

/// Workgroup side of the accumulation (`@workgroup_size(8, 8)` in the shader).
pub const WORKGROUP_SIZE: u32 = 8;

/// A WGSL float literal of `x` (always with a point or an exponent).
fn f(x: f64) -> String {
    format!("{:?}", x as f32)
}

/// The generated constants.
pub fn constants() -> String {
    let m = XYZ_TO_SRGB;
    // WGSL matrices are built from columns; the core's matrix is row major.
    let column = |c: usize| format!("vec3<f32>({}, {}, {})", f(m[0][c]), f(m[1][c]), f(m[2][c]));
    format!(
        "// Generated from skyscatter::spectrum::XYZ_TO_SRGB (spectral_wgsl.rs).\n\
         const XYZ_TO_SRGB = mat3x3<f32>({}, {}, {});\n\
         const HALF_MAX: f32 = {};\n",
        column(0),
        column(1),
        column(2),
        f(HALF_MAX as f64)
    )
}

/// The whole shader.
pub fn source() -> String {
    constants() + include_str!("spectral.wgsl")
}

#[cfg(test)]
mod tests {
    use super::*;
    use skyscatter::spectrum::srgb_from_xyz;
    use skyscatter::units::Spectrum;

    #[test]
    fn the_shader_is_valid_wgsl() {
        let module =
            naga::front::wgsl::parse_str(&source()).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&source())));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
            .validate(&module)
            .unwrap();
    }

    #[test]
    fn the_generated_matrix_is_srgb_from_xyz() {
        // Evaluate the generated constant as the shader does (columns × components) and compare
        // with the core's conversion of each unit vector.
        let text = constants();
        let inside = text.split("mat3x3<f32>(").nth(1).unwrap().split(");").next().unwrap();
        let numbers: Vec<f64> = inside
            .split("vec3<f32>(")
            .skip(1)
            .flat_map(|col| col.split(')').next().unwrap().split(','))
            .map(|s| s.trim().parse().unwrap())
            .collect();
        assert_eq!(numbers.len(), 9, "{inside}");
        for c in 0..3 {
            let unit = Spectrum::from_array(std::array::from_fn(|k| if k == c { 1.0 } else { 0.0 }));
            let expected = srgb_from_xyz(unit);
            for r in 0..3 {
                assert!((numbers[3 * c + r] - expected[r]).abs() < 1e-6, "column {c} row {r}");
            }
        }
    }
}
