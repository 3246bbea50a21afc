fn main() {
    let _ = sdf_macros::sdf! { sphere(1.0, 2.0) };
}
