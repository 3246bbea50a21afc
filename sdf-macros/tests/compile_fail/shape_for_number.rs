fn main() {
    let _ = sdf_macros::sdf! {
        let s = sphere(1.0);
        torus(s, 0.2)
    };
}
