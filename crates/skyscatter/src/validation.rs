//! Validation against the CDISORT reference data (`shared/reference/disort/`, described in its
//! README): the cases, the rays that sample them, and the error statistics.
//!
//! Geometry, as the reference README prescribes. Ground cases: the sensor at the surface point
//! P = (0, 0, R) looking up along d = (sin θv cos Δφ, sin θv sin Δφ, cos θv), the sun at
//! ω_sun = (sin θ0, 0, cos θ0). Top-of-atmosphere cases are anchored at the ground footprint: the
//! look direction d = (sin θv cos Δφ, sin θv sin Δφ, −cos θv) is defined in P's local frame, and
//! the camera sits at E = P − L d on the sphere r = 6460 km.

use crate::units::{Direction, Position, DEG};
use crate::Error;
use std::path::Path;

/// Which file a case comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sensor {
    /// `sky_ground.csv`: at the ground, looking up.
    Ground,
    /// `toa_up.csv`: at the top of the atmosphere, looking down.
    TopOfAtmosphere,
}

impl Sensor {
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Ground => "ground",
            Sensor::TopOfAtmosphere => "toa",
        }
    }

    /// The tight-test range of the reference README: view zenith ≤ 60° at the ground, nadir ≤ 50°
    /// at the top, where the pseudo-spherical solver's geometry error is below 1 %.
    pub fn max_view_angle_deg(self) -> f64 {
        match self {
            Sensor::Ground => 60.0,
            Sensor::TopOfAtmosphere => 50.0,
        }
    }
}

/// One row of a reference file.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    pub sensor: Sensor,
    pub set: char,
    pub albedo: f64,
    pub wavelength_nm: f64,
    pub sun_zenith_deg: f64,
    pub view_zenith_deg: f64,
    pub relative_azimuth_deg: f64,
    /// Diffuse radiance per unit solar irradiance. units: sr⁻¹.
    pub radiance: f64,
}

impl Row {
    /// Scattering angle Θ of the row (reference README, "Scattering angle of a row"). units: deg.
    pub fn scattering_angle_deg(&self) -> f64 {
        let (t0, tv, dphi) = (self.sun_zenith_deg * DEG, self.view_zenith_deg * DEG, self.relative_azimuth_deg * DEG);
        let c = match self.sensor {
            Sensor::Ground => t0.cos() * tv.cos() + t0.sin() * tv.sin() * dphi.cos(),
            Sensor::TopOfAtmosphere => t0.sin() * tv.sin() * dphi.cos() - t0.cos() * tv.cos(),
        };
        c.clamp(-1.0, 1.0).acos() / DEG
    }

    /// Whether the row enters the statistics: inside the tight range and at least 3° from the
    /// sun, where sun-disc handling dominates.
    pub fn included(&self) -> bool {
        self.view_zenith_deg <= self.sensor.max_view_angle_deg() + 1e-9 && self.scattering_angle_deg() >= 3.0
    }

    /// The sun direction of the case (toward the sun).
    pub fn sun_direction(&self) -> Direction {
        let t0 = self.sun_zenith_deg * DEG;
        Direction::new(t0.sin(), 0.0, t0.cos())
    }

    /// The sensor ray (origin in the planet-centred frame, look direction).
    pub fn ray(&self, bottom_radius: f64, top_radius: f64) -> (Position, Direction) {
        let (tv, dphi) = (self.view_zenith_deg * DEG, self.relative_azimuth_deg * DEG);
        let p = Position::new(0.0, 0.0, bottom_radius);
        match self.sensor {
            Sensor::Ground => (p, Direction::new(tv.sin() * dphi.cos(), tv.sin() * dphi.sin(), tv.cos())),
            Sensor::TopOfAtmosphere => {
                let d = Direction::new(tv.sin() * dphi.cos(), tv.sin() * dphi.sin(), -tv.cos());
                // Distance from P along −d to r = top: |P − L d| = top.
                let b = p.dot(-d);
                let l = -b + (b * b - (bottom_radius * bottom_radius - top_radius * top_radius)).sqrt();
                // Start a hair inside the top so the ray begins in the air.
                (p - d * (l - 1e-3), d)
            }
        }
    }
}

/// All rows of both sky files in `dir` (the `disort` folder).
pub fn load_rows(dir: &Path) -> Result<Vec<Row>, Error> {
    let mut rows = Vec::new();
    for (sensor, file) in [(Sensor::Ground, "sky_ground.csv"), (Sensor::TopOfAtmosphere, "toa_up.csv")] {
        let path = dir.join(file);
        let text =
            std::fs::read_to_string(&path).map_err(|e| Error::Io { path: path.display().to_string(), source: e })?;
        for (n, line) in text.lines().enumerate().skip(1) {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            let num = |i: usize| -> Result<f64, Error> {
                f.get(i)
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| Error::Parse(format!("{}:{}: bad field {i}", path.display(), n + 1)))
            };
            rows.push(Row {
                sensor,
                set: f.first().and_then(|s| s.chars().next()).unwrap_or('?'),
                albedo: num(1)?,
                wavelength_nm: num(2)?,
                sun_zenith_deg: num(3)?,
                view_zenith_deg: num(4)?,
                relative_azimuth_deg: num(5)?,
                radiance: num(6)?,
            });
        }
    }
    Ok(rows)
}

/// Bias, RMS and maximum of e = L/L_ref − 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct ErrorStats {
    pub bias: f64,
    pub rms: f64,
    pub max_abs: f64,
    pub count: usize,
}

impl ErrorStats {
    pub fn from_errors(errors: impl IntoIterator<Item = f64>) -> Self {
        let (mut sum, mut sum2, mut max, mut n) = (0.0, 0.0, 0.0f64, 0usize);
        for e in errors {
            sum += e;
            sum2 += e * e;
            max = max.max(e.abs());
            n += 1;
        }
        if n == 0 {
            return Self::default();
        }
        Self { bias: sum / n as f64, rms: (sum2 / n as f64).sqrt(), max_abs: max, count: n }
    }
}

/// The folder of the reference data: `$SKYSCATTER_REFERENCE`, else `shared/reference` beside
/// the repository (found from the current folder or from where this crate was built).
pub fn default_reference_dir() -> std::path::PathBuf {
    if let Ok(p) = std::env::var("SKYSCATTER_REFERENCE") {
        return p.into();
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/reference");
    for candidate in [Path::new("../shared/reference").to_path_buf(), built.clone()] {
        if candidate.join("disort").is_dir() {
            return candidate;
        }
    }
    built
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toa_camera_nadir_angles_match_the_reference_table() {
        // Reference README, limits item 4: camera nadir angle = arcsin(R sin θv/(R + H)).
        let (rb, rt) = (6_360_000.0, 6_460_000.0);
        for (tv, expected) in [(10.0, 9.84), (30.0, 29.49), (50.0, 48.95), (70.0, 67.69)] {
            let row = Row {
                sensor: Sensor::TopOfAtmosphere,
                set: 'A',
                albedo: 0.0,
                wavelength_nm: 550.0,
                sun_zenith_deg: 30.0,
                view_zenith_deg: tv,
                relative_azimuth_deg: 0.0,
                radiance: 0.0,
            };
            let (e, d) = row.ray(rb, rt);
            assert!((e.length() - rt).abs() < 0.01);
            let nadir = (-e.normalize()).dot(d).acos() / DEG;
            // The table is given to 0.01°.
            assert!((nadir - expected).abs() < 0.006, "θv {tv}: nadir {nadir} vs {expected}");
        }
    }
}

/// The scene of a group of rows: `earth-reference` with the rows' ground albedo and a unit
/// parallel sun at their sun zenith angle, sun disc excluded.
pub fn scene_for(
    albedo: f64,
    sun_zenith_deg: f64,
    mode: crate::scene::MultipleScatteringMode,
) -> Result<crate::Scene, Error> {
    let mut scene = crate::presets::scene("earth-reference")?;
    for b in &mut scene.bodies {
        b.albedo = crate::units::Spectrum::splat(albedo);
    }
    let t0 = sun_zenith_deg * DEG;
    let sun = &mut scene.suns[0];
    sun.direction = Some(Direction::new(t0.sin(), 0.0, t0.cos()));
    sun.irradiance = crate::units::Spectrum::ONE;
    scene.render.sun_disc = false;
    scene.render.multiple_scattering = mode;
    Ok(scene)
}

/// A group of rows sharing a scene: (albedo, sun zenith) and the unique rays among them.
pub struct Group {
    pub albedo: f64,
    pub sun_zenith_deg: f64,
    pub rays: Vec<(Position, Direction)>,
    /// For each row of the group: (index into all rows, ray index, channel).
    pub members: Vec<(usize, usize, usize)>,
}

/// Group `rows` (with their indices `selection`) by scene and collect their unique rays; the
/// three wavelengths of a direction share one ray.
pub fn group_rows(rows: &[Row], selection: &[usize]) -> Result<Vec<Group>, Error> {
    let scene = crate::presets::scene("earth-reference")?;
    let (rb, rt) = (scene.bodies[0].radius_m, scene.bodies[0].atmosphere.as_ref().map_or(0.0, |a| a.top_radius));
    let mut groups: Vec<Group> = Vec::new();
    for &i in selection {
        let row = &rows[i];
        let channel =
            scene.wavelengths_nm.iter().position(|w| (*w - row.wavelength_nm).abs() < 1e-9).ok_or_else(|| {
                Error::invalid("wavelength_nm", row.wavelength_nm, "one of the earth-reference channels")
            })?;
        let g = match groups.iter_mut().position(|g| g.albedo == row.albedo && g.sun_zenith_deg == row.sun_zenith_deg) {
            Some(k) => &mut groups[k],
            None => {
                groups.push(Group {
                    albedo: row.albedo,
                    sun_zenith_deg: row.sun_zenith_deg,
                    rays: Vec::new(),
                    members: Vec::new(),
                });
                groups.last_mut().expect("just pushed")
            }
        };
        let ray = row.ray(rb, rt);
        let k = match g.rays.iter().position(|r| *r == ray) {
            Some(k) => k,
            None => {
                g.rays.push(ray);
                g.rays.len() - 1
            }
        };
        g.members.push((i, k, channel));
    }
    Ok(groups)
}

/// The model radiance for each selected row, computed by `radiance(scene, rays)` per group.
/// Rows not selected get NaN.
pub fn evaluate(
    rows: &[Row],
    selection: &[usize],
    mode: crate::scene::MultipleScatteringMode,
    mut radiance: impl FnMut(crate::Scene, &[(Position, Direction)]) -> Result<Vec<crate::units::Spectrum>, Error>,
) -> Result<Vec<f64>, Error> {
    let mut out = vec![f64::NAN; rows.len()];
    for g in group_rows(rows, selection)? {
        let values = radiance(scene_for(g.albedo, g.sun_zenith_deg, mode)?, &g.rays)?;
        for (i, k, c) in g.members {
            out[i] = values[k][c];
        }
    }
    Ok(out)
}

/// The CPU model: `Context::radiance` in parallel over the rays, with the reference mode's
/// default path budget.
pub fn cpu_radiance(scene: crate::Scene, rays: &[(Position, Direction)]) -> Result<Vec<crate::units::Spectrum>, Error> {
    use rayon::prelude::*;
    let ctx = crate::Context::new(scene)?;
    Ok(rays.par_iter().map(|&(o, d)| ctx.radiance(ctx.snap_to_surface(o), d).diffuse).collect())
}

/// A fixed, seeded subset of the included rows, `n` per (sensor, set, sun zenith) case
/// spread over directions, for quick tests of slow modes.
pub fn seeded_subset(rows: &[Row], n_per_case: usize, seed: u64) -> Vec<usize> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut keys: Vec<(Sensor, char, u64)> = Vec::new();
    for r in rows {
        let k = (r.sensor, r.set, r.sun_zenith_deg.to_bits());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut chosen = Vec::new();
    for k in keys {
        // Directions of this case (one wavelength stands for the direction; all three are kept).
        let directions: Vec<(u64, u64)> = rows
            .iter()
            .filter(|r| (r.sensor, r.set, r.sun_zenith_deg.to_bits()) == k && r.included())
            .map(|r| (r.view_zenith_deg.to_bits(), r.relative_azimuth_deg.to_bits()))
            .fold(Vec::new(), |mut v, d| {
                if !v.contains(&d) {
                    v.push(d);
                }
                v
            });
        let mut picked = Vec::new();
        while picked.len() < n_per_case.min(directions.len()) {
            let d = directions[rng.random_range(0..directions.len())];
            if !picked.contains(&d) {
                picked.push(d);
            }
        }
        for (i, r) in rows.iter().enumerate() {
            if (r.sensor, r.set, r.sun_zenith_deg.to_bits()) == k
                && picked.contains(&(r.view_zenith_deg.to_bits(), r.relative_azimuth_deg.to_bits()))
            {
                chosen.push(i);
            }
        }
    }
    chosen
}
