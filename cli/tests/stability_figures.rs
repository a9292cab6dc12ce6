//! The files of `cascade-fmu stability --out`: the sweep's JSON and its root loci (every
//! eigenvalue, and the zoom on the slow modes), also for a sweep with a point that has no
//! equilibrium. The JSON's contents are checked in `stability/tests/cli.rs`.

use cascade_fmu::plots::stability::write_sweep;
use stability::{Model, SweepKind};

fn paper() -> design::Config {
    design::Config::from_toml_str(cascade_fmu::simulate::PAPER_CONFIG).unwrap()
}

#[test]
fn sweep_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    for sweep in ["load", "wc"] {
        let res =
            stability::stability_command(&paper(), sweep, None, None, 5, "full", "optimal", true)
                .unwrap();
        let files = write_sweep(&res, dir.path()).unwrap();
        assert_eq!(files.len(), 3);
        for f in &files {
            assert!(std::fs::metadata(f).unwrap().len() > 500, "{}", f.display());
        }
        assert_eq!(files[0], dir.path().join(format!("stability_{sweep}.json")));
        assert_eq!(files[1], dir.path().join(format!("root_locus_{sweep}.svg")));
        assert_eq!(
            files[2],
            dir.path().join(format!("root_locus_{sweep}_zoom.svg"))
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&files[0]).unwrap()).unwrap();
        assert_eq!(v["sweep"], sweep);
        assert_eq!(v["model"], "full");
        let svg = std::fs::read_to_string(&files[2]).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("Root locus"));
    }
    // A point without an equilibrium (the open-loop DG under a resistive load) has no
    // eigenvalues to draw: the files are still written.
    let mut req = stability::SweepRequest::paper(SweepKind::Load, Model::Paper, 1);
    (req.from, req.to) = (12.0, 12.0);
    let mut open_loop = paper();
    open_loop.set_dg_model(design::DgModel::OpenLoop);
    let res = stability::run_sweep(&open_loop, &req).unwrap();
    assert!(res.points[0].eigenvalues.is_empty());
    assert_eq!(write_sweep(&res, dir.path()).unwrap().len(), 3);
}
