use skyscatter::lighting::{cpu_panorama, LightProbe};
use skyscatter::scene::MultipleScatteringMode;
use skyscatter::validation::scene_for;
use std::sync::atomic::AtomicBool;
static CANCEL: AtomicBool = AtomicBool::new(false);

fn e(albedo: f64, sz: f64, mode: MultipleScatteringMode, width: u32) -> [f64; 3] {
    let mut scene = scene_for(albedo, sz, mode).unwrap();
    scene.observer.altitude_m = 0.0;
    if std::env::var("ISO_MIE").is_ok() {
        for c in &mut scene.bodies[0].atmosphere.as_mut().unwrap().constituents {
            if matches!(
                c.phase,
                skyscatter::phase::PhaseFunction::CornetteShanks { .. }
                    | skyscatter::phase::PhaseFunction::HenyeyGreenstein { .. }
            ) {
                c.phase = skyscatter::phase::PhaseFunction::Isotropic;
            }
        }
    }
    let p = LightProbe::channels(&scene, width, &mut |ctx| cpu_panorama(ctx, &CANCEL)).unwrap();
    let s = p.sky.irradiance_horizontal;
    [s.x, s.y, s.z]
}

fn main() {
    let cache = if std::env::var("ISO_MIE").is_ok() { "/tmp/msref_iso.txt" } else { "/tmp/msref128.txt" };
    let cases: Vec<(f64, f64)> = if std::env::var("ISO_MIE").is_ok() {
        vec![(0.0, 0.0), (0.3, 0.0), (0.3, 60.0)]
    } else {
        [0.0, 0.3].iter().flat_map(|&a| [0.0, 30.0, 60.0, 70.0, 80.0].map(move |s| (a, s))).collect()
    };
    let refs: Vec<[f64; 3]> = match std::fs::read_to_string(cache) {
        Ok(t) => t
            .lines()
            .map(|l| {
                let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect(),
        Err(_) => {
            let r: Vec<[f64; 3]> = cases
                .iter()
                .map(|&(a, s)| {
                    let v = e(a, s, MultipleScatteringMode::Reference, 128);
                    eprintln!("ref a {a} sz {s}: {v:?}");
                    v
                })
                .collect();
            std::fs::write(cache, r.iter().map(|v| format!("{} {} {}\n", v[0], v[1], v[2])).collect::<String>())
                .unwrap();
            r
        }
    };
    for (k, &(a, s)) in cases.iter().enumerate() {
        let l = e(a, s, MultipleScatteringMode::Lut, 128);
        let r = refs[k];
        println!("a {a} sz {s:>4}: lut/ref {:.4} {:.4} {:.4}", l[0] / r[0], l[1] / r[1], l[2] / r[2]);
    }
}
