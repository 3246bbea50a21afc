//! Scene faults are compile errors that name the problem and point at the token.

#[test]
fn scene_faults_are_compile_errors_at_their_tokens() {
    trybuild::TestCases::new().compile_fail("tests/compile_fail/*.rs");
}
