//! The scaling figure: the network step cost against the string length, log-log, with a
//! dashed line ∝ n through each fidelity's n = 10 point.

use plot::{Corner, Guide, LineChart, Scale, Series};
use serde_json::Value;
use std::path::Path;

use super::network::STRING_LENGTHS;

/// Log-log plot of the network step cost against n (the `network` part of the bench's JSON),
/// every fidelity, with a line ∝ n.
pub fn scaling_plot(path: &Path, network: &Value) -> Result<(), String> {
    let mut lines: Vec<Series> = Vec::new();
    let mut guides: Vec<Guide> = Vec::new();
    for s in network["strings"].as_array().into_iter().flatten() {
        let name = s["fidelity"].as_str().unwrap_or("?").to_string();
        let pts: Vec<(f64, f64)> = STRING_LENGTHS
            .iter()
            .filter_map(|n| Some((*n as f64, s["ns_per_step"][n.to_string()].as_f64()?)))
            .collect();
        // The linear-cost line through the n = 10 point.
        if let Some(&(n10, t10)) = pts.iter().find(|p| p.0 == 10.0) {
            guides.push(Guide {
                line: lines.len(),
                series: (
                    format!("{name}: ∝ n through n = 10"),
                    vec![(3.0, t10 * 3.0 / n10), (1000.0, t10 * 100.0)],
                ),
            });
        }
        lines.push((name, pts));
    }
    if lines.iter().all(|l| l.1.is_empty()) {
        return Err("no network figures to plot".into());
    }
    plot::lines_svg(
        path,
        &LineChart {
            title: "network step cost against string length (1/12800 s step)",
            x_label: "DGs in the string, n",
            y_label: "ns per step",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            x_range: Some((2.0, 1500.0)),
            lines: &lines,
            guides: &guides,
            legend: Corner::UpperLeft,
        },
    )
    .map_err(String::from)
}
