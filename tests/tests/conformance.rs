//! The conformance suite, once for each CPU evaluator.

mod f32 {
    sdf_tests::conformance_suite!(sdf_tests::conformance::F32);
}
mod f64 {
    sdf_tests::conformance_suite!(sdf_tests::conformance::F64);
}
mod gradient {
    sdf_tests::conformance_suite!(sdf_tests::conformance::Gradient);
}
mod interval {
    sdf_tests::conformance_suite!(sdf_tests::conformance::Intervals);
}
