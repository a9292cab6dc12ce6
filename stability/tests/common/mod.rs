#![allow(dead_code)]

use design::Config;
use network::Load;
use std::path::PathBuf;

pub fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

/// `examples/paper.toml`: the paper's Section 6 system with Table 1's filters.
pub fn paper() -> Config {
    Config::from_file(&examples().join("paper.toml")).unwrap()
}

/// The same with lossless filters (the paper's eqs. 3–7).
pub fn paper_lossless() -> Config {
    stability::configs::lossless(&paper())
}

/// `examples/paper.toml` with the averaged inverter without voltage control
/// (`dg_model = "open-loop"`): the filter in the string, the model of docs/design.md §11.
pub fn paper_open_loop() -> Config {
    let mut c = paper();
    c.set_dg_model(design::DgModel::OpenLoop);
    c
}

/// The open-loop model with lossless filters.
pub fn paper_open_loop_lossless() -> Config {
    stability::configs::lossless(&paper_open_loop())
}

pub fn resistive(r: f64) -> Load {
    Load { r_ohm: r, l_h: 0.0 }
}

/// The paper's Case 1 loads as series R–L.
pub fn case1(cfg: &Config) -> Vec<Load> {
    stability::tradeoff::case1_loads(cfg)
        .iter()
        .map(|l| l.load())
        .collect()
}

pub fn fmt_eigs(v: &[[f64; 2]]) -> String {
    v.iter()
        .map(|e| format!("{:.6e}{:+.6e}i", e[0], e[1]))
        .collect::<Vec<_>>()
        .join(", ")
}
