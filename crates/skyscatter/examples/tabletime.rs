use std::time::Instant;
fn main() {
    for strength in [1.0, 10.0, 100.0] {
        let mut s = skyscatter::presets::scene("earth").unwrap();
        for c in &mut s.bodies[0].atmosphere.as_mut().unwrap().constituents {
            c.strength *= strength;
        }
        let a = s.bodies[0].atmosphere.clone().unwrap();
        let t = Instant::now();
        let _ = skyscatter::Context::new(s).unwrap();
        println!(
            "strength {strength}: {} orders, Context::new {:.2} s",
            skyscatter::multiple_scattering::scattering_orders(&a),
            t.elapsed().as_secs_f64()
        );
    }
}
