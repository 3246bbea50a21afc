fn main() {
    let _ = sdf_macros::sdf! { box3(1.0) };
}
