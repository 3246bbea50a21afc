fn main() {
    // A failed `let` reports its fault once (no "unknown name `a`" where `a` is used), the
    // negative radius is reported with it, and the code after the macro is not unreachable.
    let scene = sdf_macros::sdf! {
        let a = sphre(1.0);
        a | sphere(-1.0)
    };
    let _ = &scene;
    println!("after the scene");
}
