fn main() {
    let _ = sdf_macros::sdf! {
        let radius = 1.0;
        sphere(raduis)
    };
}
