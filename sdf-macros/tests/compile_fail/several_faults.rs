fn main() {
    let _ = sdf_macros::sdf! {
        let a = sphre(1.0);
        let b = box3(1.0);
        sphere(1.0)
    };
}
