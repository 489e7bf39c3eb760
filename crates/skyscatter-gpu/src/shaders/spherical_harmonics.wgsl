// Real spherical harmonics to l = 2 (mirrors spherical_harmonics.rs): the basis in the order
// (l, m) = (0,0), (1,−1), (1,0), (1,1), (2,−2), (2,−1), (2,0), (2,1), (2,2), no Condon–Shortley
// phase (Ramamoorthi & Hanrahan 2001).

fn sh_basis(d: Direction) -> array<f32, 9> {
    return array<f32, 9>(
        0.28209479177387814,
        0.4886025119029199 * d.y,
        0.4886025119029199 * d.z,
        0.4886025119029199 * d.x,
        1.0925484305920792 * d.x * d.y,
        1.0925484305920792 * d.y * d.z,
        0.31539156525252005 * (3.0 * d.z * d.z - 1.0),
        1.0925484305920792 * d.x * d.z,
        0.5462742152960396 * (d.x * d.x - d.y * d.y),
    );
}
