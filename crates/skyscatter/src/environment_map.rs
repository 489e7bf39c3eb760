//! Cube-map environment lighting as engines consume it (`skyscatter envmap`): the sky's radiance
//! on the six faces, a mip chain prefiltered for GGX by the split-sum approximation, and the
//! diffuse map E/π.
//!
//! **Faces and texels** follow Vulkan's cube-map sampling (the KTX2 face order +X, −X, +Y, −Y,
//! +Z, −Z; Vulkan spec, "Cube Map Face Selection"): for a sampling direction r with major axis
//! r_c, texel coordinates s = ½(s_c/|r_c| + 1), t = ½(t_c/|r_c| + 1) with (s_c, t_c) =
//! (−z, −y), (z, −y), (x, z), (x, −z), (x, −y), (−x, −y) on the six faces, t growing down the
//! rows. [`face_direction`] inverts that table.
//!
//! **World → cube.** With `up = y` (the default) the cube's +X face looks east, +Y up and +Z
//! north: cube coordinates (east, up, north). An engine whose world is right-handed and y-up
//! samples a cube map with a handedness flip of its own: Bevy negates z (its
//! `environment_map.wgsl`), so a Bevy world with −z north and +x east sees north as north with no
//! rotation; three.js negates x for cube textures (`flipEnvMap`), so the same world needs the
//! environment turned by 180° about y. With `up = z` the cube coordinates are the observer's
//! (east, north, up).
//!
//! **Prefiltering** (Karis 2013, "Real Shading in Unreal Engine 4"; the convention of Khronos'
//! glTF-IBL-Sampler and Bevy's `EnvironmentMapLight`): mip m of M holds, for perceptual roughness
//! r = m / (M − 1) and α = r², the radiance seen along n with n = v = r,
//!
//! ```text
//!   L̃(n) = ∫ L(l) D(h) (n·l)⁺ dl / ∫ D(h) (n·l)⁺ dl,   h = (n + l)/|n + l|,
//!   D(h) = α² / (π ((n·h)²(α² − 1) + 1)²)                 (GGX / Trowbridge–Reitz),
//! ```
//!
//! the expectation of Karis' estimator Σ L(l_k)(n·l_k) / Σ (n·l_k) over directions l_k from
//! GGX-sampled half vectors (pdf(l) = D(h)(n·h)/(4 v·h) = D/4 when n = v). It is evaluated by that
//! estimator on a Hammersley set with filtered importance sampling (Křivánek & Colbert 2008):
//! each sample reads a box-filtered level of the source whose texel solid angle matches the
//! sample's share of the lobe, which removes the aliasing of a few hundred samples.
//! [`brute_force_ggx`] evaluates the integral directly, texel by texel, for the tests.
//!
//! **Diffuse**: E(n)/π = (1/π) ∫ L(l) (n·l)⁺ dl, the radiance of a white Lambertian surface facing
//! n, summed over a downsampled source with each texel's exact solid angle.

use crate::units::{Direction, Spectrum, PI};
use rayon::prelude::*;

/// The six faces in KTX2 / Vulkan order.
pub const FACE_NAMES: [&str; 6] = ["+X", "-X", "+Y", "-Y", "+Z", "-Z"];

/// Which world axis the cube's +Y stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CubeUp {
    /// Cube coordinates (east, up, north): +X east, +Y up, +Z north.
    Y,
    /// Cube coordinates (east, north, up): +X east, +Y north, +Z up.
    Z,
}

impl CubeUp {
    /// The observer's direction (x east, y north, z up) of cube direction `c`.
    pub fn world_from_cube(self, c: Direction) -> Direction {
        match self {
            CubeUp::Y => Direction::new(c.x, c.z, c.y),
            CubeUp::Z => c,
        }
    }

    /// The cube direction of the observer's direction `w`.
    pub fn cube_from_world(self, w: Direction) -> Direction {
        match self {
            CubeUp::Y => Direction::new(w.x, w.z, w.y),
            CubeUp::Z => w,
        }
    }

    /// What each face looks at, for the README and the tool's report.
    pub fn face_views(self) -> [&'static str; 6] {
        match self {
            CubeUp::Y => ["east", "west", "up", "down", "north", "south"],
            CubeUp::Z => ["east", "west", "north", "south", "up", "down"],
        }
    }
}

/// The unit cube direction through (u, v) ∈ [−1, 1]² of `face` (u = 2s − 1 across, v = 2t − 1
/// down): the inverse of Vulkan's face selection table.
pub fn face_direction(face: usize, u: f64, v: f64) -> Direction {
    let d = match face {
        0 => Direction::new(1.0, -v, -u),
        1 => Direction::new(-1.0, -v, u),
        2 => Direction::new(u, 1.0, v),
        3 => Direction::new(u, -1.0, -v),
        4 => Direction::new(u, -v, 1.0),
        _ => Direction::new(-u, -v, -1.0),
    };
    d.normalize()
}

/// The centre of texel (i, j) of a `size`² face as (u, v).
fn texel_uv(size: usize, i: usize, j: usize) -> (f64, f64) {
    (2.0 * (i as f64 + 0.5) / size as f64 - 1.0, 2.0 * (j as f64 + 0.5) / size as f64 - 1.0)
}

/// Solid angle of texel (i, j) of a `size`² face: the projected area of the square [u₀, u₁] ×
/// [v₀, v₁] on the unit cube, through F(u, v) = atan(uv / √(1 + u² + v²)). units: sr.
pub fn texel_solid_angle(size: usize, i: usize, j: usize) -> f64 {
    let f = |u: f64, v: f64| (u * v / (1.0 + u * u + v * v).sqrt()).atan();
    let s = 2.0 / size as f64;
    let (u0, v0) = (i as f64 * s - 1.0, j as f64 * s - 1.0);
    let (u1, v1) = (u0 + s, v0 + s);
    f(u1, v1) - f(u0, v1) - f(u1, v0) + f(u0, v0)
}

/// One cube level: six square faces of linear radiance, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Cube {
    pub size: usize,
    pub faces: [Vec<Spectrum>; 6],
}

impl Cube {
    /// Every texel from its centre's cube direction.
    pub fn from_fn(size: usize, f: impl Fn(Direction) -> Spectrum + Sync) -> Self {
        let faces = std::array::from_fn(|face| {
            (0..size * size)
                .into_par_iter()
                .map(|k| {
                    let (u, v) = texel_uv(size, k % size, k / size);
                    f(face_direction(face, u, v))
                })
                .collect()
        });
        Self { size, faces }
    }

    /// The 2 × 2 box average: each texel of the half-size level covers four whole texels.
    pub fn downsample(&self) -> Self {
        let n = (self.size / 2).max(1);
        let faces = std::array::from_fn(|face| {
            let src = &self.faces[face];
            let at = |i: usize, j: usize| src[j.min(self.size - 1) * self.size + i.min(self.size - 1)];
            (0..n * n)
                .map(|k| {
                    let (i, j) = (2 * (k % n), 2 * (k / n));
                    (at(i, j) + at(i + 1, j) + at(i, j + 1) + at(i + 1, j + 1)) * 0.25
                })
                .collect()
        });
        Self { size: n, faces }
    }

    /// Bilinear sample along cube direction `d` (clamped at the face's edges).
    pub fn sample(&self, d: Direction) -> Spectrum {
        let (face, s, t) = face_coordinates(d);
        let n = self.size;
        let x = (s * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        let y = (t * n as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        let (i0, j0) = (x.floor() as usize, y.floor() as usize);
        let (i1, j1) = ((i0 + 1).min(n - 1), (j0 + 1).min(n - 1));
        let (fx, fy) = (x - i0 as f64, y - j0 as f64);
        let f = &self.faces[face];
        let row = |j: usize| f[j * n + i0] * (1.0 - fx) + f[j * n + i1] * fx;
        row(j0) * (1.0 - fy) + row(j1) * fy
    }

    /// (direction, radiance, solid angle) of every texel.
    pub fn texels(&self) -> impl Iterator<Item = (Direction, Spectrum, f64)> + '_ {
        let n = self.size;
        (0..6).flat_map(move |face| {
            (0..n * n).map(move |k| {
                let (i, j) = (k % n, k / n);
                let (u, v) = texel_uv(n, i, j);
                (face_direction(face, u, v), self.faces[face][k], texel_solid_angle(n, i, j))
            })
        })
    }
}

/// Vulkan's face selection: (face, s, t) of cube direction `d`.
pub fn face_coordinates(d: Direction) -> (usize, f64, f64) {
    let a = d.abs();
    let (face, sc, tc, ma) = if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            (0, -d.z, -d.y, a.x)
        } else {
            (1, d.z, -d.y, a.x)
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            (2, d.x, d.z, a.y)
        } else {
            (3, d.x, -d.z, a.y)
        }
    } else if d.z >= 0.0 {
        (4, d.x, -d.y, a.z)
    } else {
        (5, -d.x, -d.y, a.z)
    };
    (face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))
}

/// The number of levels of a full mip chain from `size` to 1.
pub fn mip_count(size: usize) -> usize {
    (usize::BITS - size.max(1).leading_zeros()) as usize
}

/// Perceptual roughness of mip `m` of `mips`: r = m / (M − 1).
pub fn mip_roughness(m: usize, mips: usize) -> f64 {
    if mips <= 1 {
        0.0
    } else {
        m as f64 / (mips - 1) as f64
    }
}

/// GGX normal distribution D(n·h) for α = r². units: sr⁻¹.
fn ggx_d(n_dot_h: f64, alpha: f64) -> f64 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// Van der Corput radical inverse in base 2 (the Hammersley set's second coordinate).
fn radical_inverse(mut bits: u32) -> f64 {
    bits = bits.rotate_right(16);
    bits = ((bits & 0x5555_5555) << 1) | ((bits & 0xAAAA_AAAA) >> 1);
    bits = ((bits & 0x3333_3333) << 2) | ((bits & 0xCCCC_CCCC) >> 2);
    bits = ((bits & 0x0F0F_0F0F) << 4) | ((bits & 0xF0F0_F0F0) >> 4);
    bits = ((bits & 0x00FF_00FF) << 8) | ((bits & 0xFF00_FF00) >> 8);
    bits as f64 * (1.0 / 4_294_967_296.0)
}

/// Samples per texel of a prefiltered mip (glTF-IBL-Sampler's default too): with filtered
/// importance sampling, 1024 keep the narrow lobes within 1 % of the brute-force convolution on
/// Earth's skies, where 256 leave 2–4 % (`tests/environment_map.rs`).
pub const GGX_SAMPLES: u32 = 1024;

/// From this roughness on (α ≥ 1/4, lobes tens of degrees wide) a mip is the convolution itself,
/// summed over the source box-filtered to [`BROAD_LOBE_SOURCE_SIZE`]² faces: exact where sampling
/// is noisiest (a wide lobe catches the sun's aureole with a few samples), and cheap, as those
/// mips have few texels.
pub const BROAD_LOBE_ROUGHNESS: f64 = 0.5;
pub const BROAD_LOBE_SOURCE_SIZE: usize = 32;

/// One GGX sample in the frame of the normal (z along n = v): the reflected direction, its n·l
/// weight and the source level it reads. The set depends on α and the source size only, so a mip
/// computes it once for all its texels.
#[derive(Clone, Copy, Debug)]
struct GgxSample {
    l_local: Direction,
    n_dot_l: f64,
    level: usize,
    level_fraction: f64,
}

/// The Hammersley set of `samples` GGX half vectors for α, as reflected directions with n·l > 0.
fn ggx_samples(alpha: f64, samples: u32, source_size: usize, levels: usize) -> Vec<GgxSample> {
    // Solid angle of one texel of the source at a face's centre.
    let omega_texel = 4.0 * PI / (6.0 * (source_size * source_size) as f64);
    (0..samples)
        .filter_map(|k| {
            let (xi1, xi2) = ((k as f64 + 0.5) / samples as f64, radical_inverse(k));
            let phi = 2.0 * PI * xi1;
            let cos_h = ((1.0 - xi2) / (1.0 + (alpha * alpha - 1.0) * xi2)).sqrt();
            let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
            let h = Direction::new(sin_h * phi.cos(), sin_h * phi.sin(), cos_h);
            // l = 2(n·h)h − n with n = z.
            let l = h * (2.0 * cos_h) - Direction::Z;
            if l.z <= 0.0 {
                return None;
            }
            // pdf(l) = D/4 with n = v; the sample stands for 1/(N pdf) of the sphere.
            let pdf = ggx_d(cos_h, alpha) * 0.25;
            let omega_sample = 1.0 / (samples as f64 * pdf);
            // Křivánek & Colbert's level, without their +1 bias: that over-blurs the aureole and
            // the horizon by 2–4 % at 1024 samples, where no bias stays within 1 %.
            let lod = (0.5 * (omega_sample / omega_texel).log2()).clamp(0.0, (levels - 1) as f64);
            Some(GgxSample { l_local: l, n_dot_l: l.z, level: lod.floor() as usize, level_fraction: lod.fract() })
        })
        .collect()
}

/// The prefiltered radiance along `n` from `chain` (the source and its box downsamplings,
/// finest first) by filtered importance sampling over `set` (`ggx_samples` for α).
fn prefiltered_from_set(chain: &[Cube], n: Direction, set: &[GgxSample]) -> Spectrum {
    let (t, b) = crate::geometry::orthonormal_basis(n);
    let (mut sum, mut weight) = (Spectrum::ZERO, 0.0);
    for s in set {
        let l = t * s.l_local.x + b * s.l_local.y + n * s.l_local.z;
        let l1 = (s.level + 1).min(chain.len() - 1);
        let value = chain[s.level].sample(l) * (1.0 - s.level_fraction) + chain[l1].sample(l) * s.level_fraction;
        sum += value * s.n_dot_l;
        weight += s.n_dot_l;
    }
    if weight > 0.0 {
        sum / weight
    } else {
        chain[0].sample(n)
    }
}

/// The prefiltered radiance along `n` by direct summation over every texel of `source`, each
/// split into `split`² sub-texels of its constant radiance: the integral the importance sampler
/// estimates, for the tests. units: those of the source.
pub fn brute_force_ggx(source: &Cube, n: Direction, alpha: f64, split: usize) -> Spectrum {
    let size = source.size * split;
    let texels: Vec<(Direction, Spectrum, f64)> = (0..6)
        .flat_map(|face| {
            (0..size * size).map(move |k| {
                let (i, j) = (k % size, k / size);
                let (u, v) = texel_uv(size, i, j);
                let radiance = source.faces[face][(j / split) * source.size + i / split];
                (face_direction(face, u, v), radiance, texel_solid_angle(size, i, j))
            })
        })
        .collect();
    ggx_convolution(&texels, n, alpha)
}

/// Σ L D(h) (n·l)⁺ ΔΩ / Σ D(h) (n·l)⁺ ΔΩ over `texels` (direction, radiance, solid angle).
fn ggx_convolution(texels: &[(Direction, Spectrum, f64)], n: Direction, alpha: f64) -> Spectrum {
    let (mut sum, mut weight) = (Spectrum::ZERO, 0.0);
    for &(l, radiance, omega) in texels {
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 {
            continue;
        }
        let h = (n + l).normalize();
        let w = ggx_d(n.dot(h), alpha) * n_dot_l * omega;
        sum += radiance * w;
        weight += w;
    }
    sum / weight
}

/// The sky's cube: each texel the radiance (from `radiance`, in the observer's frame) along its
/// centre's direction.
pub fn sky_cube(size: usize, up: CubeUp, radiance: impl Fn(Direction) -> Spectrum + Sync) -> Cube {
    Cube::from_fn(size, |c| radiance(up.world_from_cube(c)))
}

/// The level of `source`'s box-filtered chain with faces of `size`² (or `source` where smaller).
pub fn downsampled_to(source: &Cube, size: usize) -> Cube {
    let mut c = source.clone();
    while c.size > size.max(1) {
        c = c.downsample();
    }
    c
}

/// The specular levels: mip 0 is `source` itself, mip m prefiltered for r = m/(M − 1).
pub fn prefiltered_levels(source: &Cube, samples: u32) -> Vec<Cube> {
    let mut chain = vec![source.clone()];
    while chain.last().is_some_and(|c| c.size > 1) {
        let next = chain.last().expect("non-empty").downsample();
        chain.push(next);
    }
    let mips = mip_count(source.size);
    // The broad lobes' source: the chain's level of BROAD_LOBE_SOURCE_SIZE² (or the source
    // where smaller), its texels' directions and solid angles taken once for every texel.
    let broad = chain.iter().find(|c| c.size <= BROAD_LOBE_SOURCE_SIZE).unwrap_or(source);
    let broad_texels: Vec<(Direction, Spectrum, f64)> = broad.texels().collect();
    (0..mips)
        .map(|m| {
            if m == 0 {
                return source.clone();
            }
            let r = mip_roughness(m, mips);
            let size = (source.size >> m).max(1);
            if r >= BROAD_LOBE_ROUGHNESS {
                Cube::from_fn(size, |n| ggx_convolution(&broad_texels, n, r * r))
            } else {
                let set = ggx_samples(r * r, samples, source.size, chain.len());
                Cube::from_fn(size, |n| prefiltered_from_set(&chain, n, &set))
            }
        })
        .collect()
}

/// Face size of the source the diffuse map sums over: 32² faces integrate a uniform sky's
/// cosine lobe to 4e-5, and a finer source adds nothing the lobe would not smooth away.
pub const DIFFUSE_SOURCE_SIZE: usize = 32;

/// The diffuse map of `size`²: E(n)/π from `source` (any resolution), summed over its box-filtered
/// level of `DIFFUSE_SOURCE_SIZE`².
pub fn diffuse_map(source: &Cube, size: usize) -> Cube {
    let texels: Vec<(Direction, Spectrum, f64)> = downsampled_to(source, DIFFUSE_SOURCE_SIZE).texels().collect();
    Cube::from_fn(size, |n| {
        let e: Spectrum = texels.iter().map(|(l, radiance, omega)| *radiance * (n.dot(*l).max(0.0) * omega)).sum();
        e / PI
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_invert_vulkans_selection_table() {
        for face in 0..6 {
            for (i, j) in [(0, 0), (3, 1), (7, 7), (2, 6)] {
                let (u, v) = texel_uv(8, i, j);
                let (f, s, t) = face_coordinates(face_direction(face, u, v));
                assert_eq!(f, face);
                assert!((s - (i as f64 + 0.5) / 8.0).abs() < 1e-12 && (t - (j as f64 + 0.5) / 8.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn texel_solid_angles_cover_the_sphere() {
        for size in [1, 2, 7, 64] {
            let total: f64 = (0..size * size).map(|k| texel_solid_angle(size, k % size, k / size)).sum::<f64>() * 6.0;
            assert!((total - 4.0 * PI).abs() < 1e-12, "{size}: {total}");
        }
    }

    #[test]
    fn a_uniform_sky_prefilters_to_itself() {
        let cube = Cube::from_fn(16, |_| Spectrum::new(1.0, 2.0, 3.0));
        for level in prefiltered_levels(&cube, 64) {
            for f in &level.faces {
                assert!(f.iter().all(|v| (*v - Spectrum::new(1.0, 2.0, 3.0)).abs().max_element() < 1e-12));
            }
        }
        // E/π of a uniform radiance L is L, to the texel quadrature's error at the cosine's
        // kink (n·l = 0): measured 2e-4 with 32² source faces.
        let source = Cube::from_fn(32, |_| Spectrum::new(1.0, 2.0, 3.0));
        let d = diffuse_map(&source, 4);
        let worst = d
            .faces
            .iter()
            .flatten()
            .map(|v| ((*v / Spectrum::new(1.0, 2.0, 3.0)) - 1.0).abs().max_element())
            .fold(0.0, f64::max);
        eprintln!("diffuse map of a uniform sky: worst relative error {worst:.2e}");
        assert!(worst < 1e-3, "{worst}");
    }

    #[test]
    fn the_ggx_lobe_integrates_to_one() {
        // ∫ D(h) (n·h) dω_h = 1 for any α.
        for alpha in [0.05, 0.3, 1.0] {
            // Fine enough to resolve the α = 0.05 peak, 1 − μ ~ α²/2 wide.
            let n = 400_000;
            let s: f64 = (0..n)
                .map(|k| {
                    let mu = (k as f64 + 0.5) / n as f64;
                    ggx_d(mu, alpha) * mu * 2.0 * PI / n as f64
                })
                .sum();
            assert!((s - 1.0).abs() < 2e-3, "α {alpha}: {s}");
        }
    }

    #[test]
    fn mip_chain_and_roughness() {
        assert_eq!(mip_count(256), 9);
        assert_eq!(mip_count(1), 1);
        assert_eq!(mip_roughness(0, 9), 0.0);
        assert_eq!(mip_roughness(8, 9), 1.0);
    }
}
