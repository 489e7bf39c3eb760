use skyscatter::scene::MultipleScatteringMode;
use skyscatter::units::{Direction, Spectrum};
use skyscatter::{presets, Context, Scene};
fn colour_ratios(scene: &Scene, sun_el: f64) -> (f64, f64) {
    let mut scene = scene.clone();
    scene.suns[0].elevation_deg = sun_el;
    scene.suns[0].azimuth_deg = 0.0;
    scene.render.sun_disc = false;
    let ctx = Context::new(scene).unwrap();
    let o = ctx.scene.observer_position();
    let sun = Scene::direction_from_elevation_azimuth(sun_el.to_radians(), 0.0);
    let across = Direction::X;
    let over = across.cross(sun);
    let ring = |angle_deg: f64| -> Vec<Direction> {
        let t = angle_deg.to_radians();
        (0..24)
            .map(|k| {
                let psi = (k as f64 * 15.0).to_radians();
                (sun * t.cos() + (across * psi.cos() + over * psi.sin()) * t.sin()).normalize()
            })
            .filter(|d| d.z > 0.02)
            .collect()
    };
    let ratio = |dirs: Vec<Direction>| {
        let l: Spectrum = dirs.iter().map(|d| ctx.radiance(o, *d).diffuse).sum();
        eprintln!("  sum {:.4e} {:.4e} {:.4e}", l.x, l.y, l.z);
        l.z / l.x
    };
    let near: Vec<Direction> = [1.0, 2.0, 3.5, 5.0].iter().flat_map(|&a| ring(a)).collect();
    (ratio(near), ratio(ring(90.0)))
}
fn main() {
    let mode = std::env::args().nth(1).unwrap_or("lut".into());
    let mut scene = presets::scene("mars").unwrap();
    scene.render.multiple_scattering =
        if mode == "reference" { MultipleScatteringMode::Reference } else { MultipleScatteringMode::Lut };
    for el in [15.0, 20.0, 30.0, 45.0] {
        let (n, f) = colour_ratios(&scene, el);
        println!("{mode} sun {el}: near {n:.3} far {f:.3}");
    }
}
