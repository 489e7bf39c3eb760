fn main() {
    for name in skyscatter::presets::names() {
        let s = skyscatter::presets::scene(name).unwrap();
        for b in &s.bodies {
            if let Some(a) = &b.atmosphere {
                println!(
                    "{name}: τ_s {:?} → {} orders",
                    a.vertical_scattering_optical_depth(),
                    skyscatter::multiple_scattering::scattering_orders(a)
                );
            }
        }
    }
}
