//! `sdf!{}`: scenes embedded in Rust, checked at compile time.
//!
//! Not built yet (issue 4): this crate holds the macro's place in the workspace. Until it
//! lands, embed scenes with the builder API (`sdf_dsl::prelude`) or parse scene text with
//! `sdf_dsl::parse_scene`.
