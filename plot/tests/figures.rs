//! Each kind of figure written to a file: an SVG with its title, labels and legend.

use plot::*;

fn read(path: &std::path::Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(100)]);
    s
}

#[test]
fn panels_with_legends_inside_or_beside() {
    let dir = tempfile::tempdir().unwrap();
    let panels = vec![
        Panel {
            title: "(a) one series".into(),
            y_label: "P (W)".into(),
            series: vec![("P_load".into(), vec![(0.0, 1.0), (1.0, 2.0)])],
        },
        Panel {
            title: "(b) two series".into(),
            y_label: "f (Hz)".into(),
            series: vec![
                ("DG1".into(), vec![(0.0, 50.0), (1.0, 50.1)]),
                ("DG2".into(), vec![(0.5, 49.9)]),
            ],
        },
    ];
    for legend in [PanelLegend::Inside, PanelLegend::Beside] {
        let p = dir.path().join(format!("{legend:?}.svg"));
        panels_svg(
            &p,
            &Panels {
                title: "Fig. X — test",
                x_label: "t (s)",
                panels: &panels,
                legend,
            },
        )
        .unwrap();
        let s = read(&p);
        for text in ["Fig. X — test", "(a) one series", "t (s)", "f (Hz)"] {
            assert!(s.contains(text), "{legend:?}: {text}");
        }
        // Inside: a legend in the panel of two series; beside: the first panel's names.
        let named = if legend == PanelLegend::Inside {
            "DG2"
        } else {
            "P_load"
        };
        assert!(s.contains(named), "{legend:?}");
        // The lone point of DG2 is a dot.
        assert!(s.contains("<circle"), "{legend:?}");
    }
}

#[test]
fn line_chart_on_log_axes_with_guides() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("lines.svg");
    let lines = vec![
        (
            "phasor".to_string(),
            vec![(3.0, 100.0), (10.0, 300.0), (1000.0, 3e4)],
        ),
        (
            "emt".to_string(),
            vec![(3.0, 1e3), (10.0, 0.0), (1000.0, 3e5)],
        ),
    ];
    let guides = [Guide {
        line: 0,
        series: ("phasor: ∝ n".into(), vec![(3.0, 90.0), (1000.0, 3e4)]),
    }];
    lines_svg(
        &p,
        &LineChart {
            title: "cost against n",
            x_label: "n",
            y_label: "ns",
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            x_range: Some((2.0, 1500.0)),
            lines: &lines,
            guides: &guides,
            legend: Corner::UpperLeft,
        },
    )
    .unwrap();
    let s = read(&p);
    for text in ["cost against n", "phasor: ∝ n", "emt", "<circle"] {
        assert!(s.contains(text), "{text}");
    }
}

#[test]
fn a_chart_with_nothing_to_show_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("empty.svg");
    let lines = vec![("x".to_string(), vec![(1.0, -1.0), (2.0, f64::NAN)])];
    let e = lines_svg(
        &p,
        &LineChart {
            title: "nothing",
            x_label: "x",
            y_label: "y",
            x_scale: Scale::Linear,
            y_scale: Scale::Log,
            x_range: None,
            lines: &lines,
            guides: &[],
            legend: Corner::UpperRight,
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("nothing: nothing to plot"), "{e}");
    assert!(e.to_string().starts_with("plot "), "{e}");
}

#[test]
fn root_locus_marks_labelled_steps() {
    let dir = tempfile::tempdir().unwrap();
    let steps: Vec<LocusStep> = (0..3)
        .map(|k| LocusStep {
            label: (k != 1).then(|| format!("{k} ohm")),
            eigenvalues: vec![
                (0.0, 0.0),
                (-1.0 - k as f64, 2.0),
                (-1.0 - k as f64, -2.0),
                (-500.0, 0.0),
            ],
        })
        .collect();
    for view in [View::All, View::Slow] {
        let p = dir.path().join(format!("{view:?}.svg"));
        root_locus_svg(
            &p,
            &RootLocus {
                title: "Root locus, test",
                steps: &steps,
                view,
            },
        )
        .unwrap();
        let s = read(&p);
        for text in [
            "Root locus, test",
            "Re λ (1/s)",
            "Im λ (rad/s)",
            "0 ohm",
            "2 ohm",
        ] {
            assert!(s.contains(text), "{view:?}: {text}");
        }
        assert!(!s.contains("1 ohm"), "{view:?}");
    }
}
