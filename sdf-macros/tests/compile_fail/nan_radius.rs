fn main() {
    let _ = sdf_macros::sdf! { sphere(0.0 / 0.0) };
}
