//! Fig. 3 against tests instead of iterations: the mean h_abs of the fittest
//! model at the end of each iteration, from `simulate --json` files, with
//! x = iteration × tests per iteration.
//!
//! `cargo run --release -p bodyschema-host --example fig_tests -- OUT.svg TITLE LABEL:TESTS_PER_ITERATION:FILE.json ...`
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use bodyschema_host::plot::{Chart, Series};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut chart = Chart::new(
        &args[2],
        "tests performed",
        "mean h_abs of the fittest model",
    );
    for (colour, spec) in args[3..].iter().enumerate() {
        let mut parts = spec.splitn(3, ':');
        let label = parts.next().unwrap().to_string();
        let per: f64 = parts.next().unwrap().parse().unwrap();
        let text = std::fs::read_to_string(parts.next().unwrap()).unwrap();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        let curve = json["mean_fittest_h_abs_by_iteration"].as_array().unwrap();
        let points = curve
            .iter()
            .enumerate()
            .map(|(i, v)| ((i + 1) as f64 * per, v.as_f64().unwrap()))
            .collect();
        chart.series.push(Series {
            label,
            points,
            colour,
            dotted: false,
        });
    }
    chart.write(std::path::Path::new(&args[1])).unwrap();
}
