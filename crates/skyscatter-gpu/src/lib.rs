//! skyscatter-gpu: the core's atmosphere model on the GPU, through wgpu compute passes and WGSL
//! shaders that mirror the core's modules function for function (`phase.wgsl` / `phase.rs`,
//! `transmittance.wgsl` / `transmittance.rs`, …), tested against the CPU reference renderer.
//!
//! - [`SkyRenderer`]: the library API for wgpu programs (created from a device and queue,
//!   updated from a [`skyscatter::Scene`], recording into the caller's encoder and target, and
//!   applying aerial perspective to the caller's colour and depth buffers).
//! - [`headless`]: a device of its own, pictures and ray queries read back (the CLI's `--gpu`).
//! - [`bench`]: per-pass GPU timestamps of whole frames on both paths.
//! - [`shaders`], [`bindings`], [`constants`], [`uniforms`]: how the WGSL is assembled and what
//!   host and shaders share, each from one Rust source of truth.

pub mod bench;
pub mod bindings;
pub mod constants;
pub mod headless;
pub mod renderer;
pub mod shaders;
pub mod shape;
pub mod uniforms;

pub use headless::{Gpu, Image, NO_ADAPTER};
pub use renderer::{Path, SkyRenderer};
pub use uniforms::DepthProjection;
