//! `sdf stress`: the hard cases, per method, against their interval references.

use std::path::PathBuf;

use sdf_runtime::accuracy;
use sdf_runtime::dsl::march::Method;

use crate::Failure;
use crate::files::{progress, write_atomically};

#[derive(clap::Args)]
pub struct Args {
    /// Write the table as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// The methods to run (repeatable; default: all).
    #[arg(long = "method")]
    methods: Vec<String>,
}

pub fn run(args: Args) -> Result<(), Failure> {
    let methods: Vec<Method> = if args.methods.is_empty() {
        Method::ALL.to_vec()
    } else {
        args.methods
            .iter()
            .map(|m| crate::options::parse_method(m))
            .collect::<Result<_, _>>()?
    };
    let cases = accuracy::stress::cases().len() as u64;
    let bar = progress(cases, "stress cases");
    let rows = accuracy::run_stress(&methods, &|_| bar.inc(1)).map_err(Failure::runtime)?;
    bar.finish_and_clear();
    println!(
        "{:<26} {:<8} {:>6} {:>6} {:>11} {:>6} {:>7} {:>10} {:>11}",
        "case",
        "method",
        "f.hit",
        "f.miss",
        "depth p95",
        "nonfin",
        "limit%",
        "terminated",
        "evals/pixel"
    );
    for r in &rows {
        let a = &r.accuracy;
        println!(
            "{:<26} {:<8} {:>6} {:>6} {:>11.3e} {:>6} {:>7.1} {:>10} {:>11.1}",
            r.case,
            r.method,
            a.false_hits,
            a.false_misses,
            a.depth_error.p95,
            a.non_finite,
            100.0 * a.limit_rate,
            if r.terminated {
                "yes"
            } else if r.limit_expected.is_some() {
                "expected"
            } else {
                "NO"
            },
            a.evaluations.mean
        );
    }
    if let Some(path) = &args.json {
        write_atomically(
            path,
            serde_json::to_string_pretty(&rows)
                .expect("serialises")
                .as_bytes(),
        )?;
    }
    Ok(())
}
