fn main() {
    let _ = sdf_macros::sdf! { sphre(1.0) };
}
