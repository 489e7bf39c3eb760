//! The skyscatter web viewer.
//!
//! The page (`www/`) owns the controls, the URL and the animation; this crate owns everything
//! that knows the model: which controls a preset has and what they change ([`state`], plain Rust,
//! tested on the host), and, on wasm32 only, the canvas: skyscatter-gpu's `SkyRenderer` (the
//! same WGSL as the native GPU path), which draws the LUT path straight into the canvas with its
//! render pass (`record_display`), tone-mapped as the core's `ToneMap` does; other frames (the
//! march) it writes as linear radiance, which the display pass (`display`) tone-maps (`viewer`). Spectral pictures
//! render each batch of three wavelengths in turn and sum them in CIE XYZ on the GPU
//! (`spectral`, its shader's constants generated from the core's in [`spectral_wgsl`]).
//!
//! `scripts/build-web.sh` builds it for `wasm32-unknown-unknown`, runs `wasm-bindgen` and writes
//! the page and the module to `crates/skyscatter-web/dist/`, which `skyscatter view` embeds.
//! On the host the crate is only [`state`] and [`spectral_wgsl`], so a plain `cargo build` needs no wasm tools.

pub mod spectral_wgsl;
pub mod state;

/// The lit sphere's shader (`sphere.rs`) and the renderer's WGSL modules it is assembled with,
/// in order, after the two aliases it needs: here so that a host test validates the assembly.
pub const SPHERE_WGSL: &str = include_str!("sphere.wgsl");
pub const SPHERE_MODULES: [&str; 3] = ["tone_map", "full_screen", "spherical_harmonics"];
pub const SPHERE_PRELUDE: &str = "alias Spectrum = vec3<f32>;\nalias Direction = vec3<f32>;\n";

#[cfg(target_arch = "wasm32")]
mod display;
#[cfg(target_arch = "wasm32")]
mod spectral;
#[cfg(target_arch = "wasm32")]
mod sphere;
#[cfg(target_arch = "wasm32")]
mod viewer;
