//! `sdf stress`: the hard cases, per method, against their interval references.

use std::path::PathBuf;

use sdf_runtime::accuracy::{self, StressRow};
use sdf_runtime::march::Method;

use crate::Failure;
use crate::files::{progress, write_json};

#[derive(clap::Args)]
pub struct Args {
    /// Write the table as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// The methods to run (repeatable; default: all).
    #[arg(long = "method")]
    methods: Vec<String>,
}

/// The goals of a stress row (`accuracy::row_goals`), as short tags for the table, and the
/// ones it falls short of. Every row is held to the default method's goals, so the other
/// methods can be compared.
struct Goals {
    tags: Vec<&'static str>,
    faults: Vec<String>,
}

fn goals(rows: &[StressRow], r: &StressRow) -> Goals {
    let goals = accuracy::row_goals(rows, r);
    Goals {
        tags: goals.iter().map(|g| g.tag).collect(),
        faults: goals.into_iter().filter_map(|g| g.fault).collect(),
    }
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
    let goals: Vec<Goals> = rows.iter().map(|r| goals(&rows, r)).collect();
    println!(
        "{:<26} {:<8} {:>6} {:>6} {:>11} {:>6} {:>7} {:>10} {:>11}  goal",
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
    for (r, g) in rows.iter().zip(&goals) {
        let a = &r.accuracy;
        println!(
            "{:<26} {:<8} {:>6} {:>6} {:>11.3e} {:>6} {:>7.1} {:>10} {:>11.1}  {:<6} {}",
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
            a.evaluations.mean,
            if g.faults.is_empty() { "met" } else { "MISSED" },
            g.tags.join(" ")
        );
    }
    let default = Method::default();
    println!(
        "\ngoal: the goals of the row's case, and whether the row meets them (met) or not (MISSED):\n  \
         finite       no non-finite value\n  \
         no-f.hit     no false hit (exact scenes that f32 can hold)\n  \
         ends         no ray runs out of steps (cases that do not expect the limit)\n  \
         p95<=sphere  a depth error p95 no worse than the sphere method's, on the pixels both hit\n\
         The goals are the default method's ({}); the other methods are held to them for comparison.",
        default.name()
    );
    if goals.iter().any(|g| !g.faults.is_empty()) {
        println!("Missed:");
    }
    for (r, g) in rows.iter().zip(&goals) {
        for fault in &g.faults {
            println!("  {} on {}: {fault}", r.method, r.case);
        }
    }
    let verdict = if !methods.contains(&default) {
        println!(
            "{} (the default method) was not run: no verdict.",
            default.name()
        );
        Ok(())
    } else {
        let faults = accuracy::stress_goals(&rows, default);
        let compared = if methods.contains(&Method::Sphere) {
            ""
        } else {
            " (p95<=sphere not measured: run --method sphere too)"
        };
        if faults.is_empty() {
            println!(
                "{} (the default method) meets every goal on all {cases} cases{compared}.",
                default.name()
            );
            Ok(())
        } else {
            Err(Failure::failed_check(format!(
                "stress failed: {} (the default method) misses {} goals{compared}",
                default.name(),
                faults.len()
            )))
        }
    };
    if let Some(path) = &args.json {
        let json: Vec<serde_json::Value> = rows
            .iter()
            .zip(&goals)
            .map(|(r, g)| {
                let mut v = serde_json::to_value(r).expect("a row serialises");
                v["goals"] = g.tags.clone().into();
                v["goals_met"] = g.faults.is_empty().into();
                v["goal_faults"] = g.faults.clone().into();
                v
            })
            .collect();
        write_json(path, &json.into())?;
    }
    verdict
}
