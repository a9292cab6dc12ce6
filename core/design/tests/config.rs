//! Configuration errors name the key.

use design::Config;

/// A minimal configuration without the LC filter.
const NO_FILTER: &str = r#"
[grid]
v_pcc_v = 110.0
f_min_hz = 49.0
f_max_hz = 51.0
h_hz_per_pu = 0.1
s_base_va = 1000.0
w_c_rad_s = 314.159

[[dg]]
name = "A"
cost = { a = 0.25 }
p_max_w = 1000.0

[[dg]]
name = "B"
cost = { piecewise = [[0.0, 0.0], [500.0, 50.0], [1000.0, 150.0]] }
p_max_w = 1000.0
"#;

/// A minimal configuration: the default double loop needs the filter it regulates.
const FILTER: &str = "l_f_h = 1.5e-3\nr_f_ohm = 0.4\nc_f_f = 20e-6\nr_d_ohm = 3.3\n";

fn good() -> String {
    NO_FILTER.replace(
        "w_c_rad_s = 314.159\n",
        &format!("w_c_rad_s = 314.159\n{FILTER}"),
    )
}

fn err(text: &str) -> String {
    Config::from_toml_str(text).unwrap_err().to_string()
}

#[test]
fn good_config_with_defaults() {
    let c = Config::from_toml_str(&good()).unwrap();
    assert_eq!(c.dg[0].p_min_w, 0.0);
    assert!((c.i_min_a() - 0.01 * 2000.0 / 110.0).abs() < 1e-12);
    assert_eq!(c.f_nom_hz(), 50.0);
    assert_eq!(c.grid.phi_min, 1e-3);
    assert_eq!(c.filter(0).unwrap().l_f_h, 1.5e-3);
    // The default double loop needs the filter it regulates: one line naming the key, the
    // model and the way out.
    let e = err(NO_FILTER);
    assert!(
        e.starts_with("dg[0].l_f_h: missing")
            && e.contains("\"double-loop\" (the default)")
            && e.contains("dg_model = \"ideal\""),
        "{e}"
    );
    assert!(!e.contains('\n'));
    let ideal = NO_FILTER.replace(
        "w_c_rad_s = 314.159\n",
        "w_c_rad_s = 314.159\ndg_model = \"ideal\"\n",
    );
    let c = Config::from_toml_str(&ideal).unwrap();
    assert!(c.filter(0).unwrap_err().to_string().contains("dg[0].l_f_h"));
    assert_eq!(c.network_filter(0).unwrap().l_f_h, 0.0);
    assert!(c.table().unwrap().exact);
}

#[test]
fn unknown_keys_are_named() {
    let e = err(&good().replace("v_pcc_v", "v_pcc"));
    assert!(e.contains("v_pcc"), "{e}");
    let e = err(&good().replace(
        "p_max_w = 1000.0\n\n[[dg]]",
        "p_max_w = 1000.0\nq_max = 5.0\n\n[[dg]]",
    ));
    assert!(e.starts_with("dg[0]") && e.contains("q_max"), "{e}");
    let e = err(&good().replace("cost = { a = 0.25 }", "cost = { a = 0.25, d = 1.0 }"));
    assert!(e.contains("dg[0].cost") && e.contains("`d`"), "{e}");
}

#[test]
fn bad_values_are_named() {
    let cases = [
        (
            "h_hz_per_pu = 0.1",
            "h_hz_per_pu = -0.1",
            "grid.h_hz_per_pu",
        ),
        ("h_hz_per_pu = 0.1", "h_hz_per_pu = nan", "grid.h_hz_per_pu"),
        ("f_max_hz = 51.0", "f_max_hz = 48.0", "grid.f_max_hz"),
        ("v_pcc_v = 110.0", "v_pcc_v = \"110\"", "grid.v_pcc_v"),
        ("v_pcc_v = 110.0", "v_pcc_v = 0.0", "grid.v_pcc_v"),
        ("w_c_rad_s = 314.159", "w_c_rad_s = inf", "grid.w_c_rad_s"),
        ("cost = { a = 0.25 }", "cost = { a = -0.25 }", "dg[0].cost"),
        ("cost = { a = 0.25 }", "cost = { b = 0.25 }", "dg[0].cost.a"),
        (
            "cost = { a = 0.25 }",
            "cost = { a = 0.25, poly = [1.0] }",
            "dg[0].cost",
        ),
        ("[500.0, 50.0]", "[500.0, 100.0]", "dg[1].cost"),
        ("name = \"B\"", "name = \"A\"", "dg[1].name"),
    ];
    for (from, to, key) in cases {
        let text = good().replacen(from, to, 1);
        assert_ne!(text, good(), "{from}");
        let e = err(&text);
        assert!(e.starts_with(key), "{to}: `{e}` does not start with {key}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn inverted_limits_and_missing_keys() {
    let e = err(&good().replacen("p_max_w = 1000.0", "p_min_w = 900.0\np_max_w = 100.0", 1));
    assert!(
        e.starts_with("dg[0].p_min_w") && e.contains("inverted"),
        "{e}"
    );
    let e = err(&good().replacen("p_max_w = 1000.0", "", 1));
    assert!(e.starts_with("dg[0]") && e.contains("p_max_w"), "{e}");
    let e = err(&good().replace("w_c_rad_s = 314.159\n", ""));
    assert!(e.starts_with("grid") && e.contains("w_c_rad_s"), "{e}");
    let e = err("[grid]\nv_pcc_v = 1\n[[dg]]\nname=");
    assert!(e.contains("line 4"), "{e}");
    assert!(!e.contains('\n'));
}

#[test]
fn frequency_range_must_hold_rated_load() {
    // f_min + h·ΣP_max/S_base = 49 + 1.5·2 = 52 Hz > 51 Hz.
    let e = err(&good().replace("h_hz_per_pu = 0.1", "h_hz_per_pu = 1.5"));
    assert!(e.starts_with("grid.h_hz_per_pu") && e.contains("52"), "{e}");
}

#[test]
fn inner_voltage_loop_removes_the_filter_from_the_network() {
    let with = NO_FILTER.replace(
        "w_c_rad_s = 314.159\n",
        "w_c_rad_s = 314.159\nl_f_h = 1e-3\nr_f_ohm = 0.1\nc_f_f = 1e-5\nr_d_ohm = 2.0\n",
    );
    let c = Config::from_toml_str(&with).unwrap();
    assert_eq!(c.network_filter(1).unwrap().l_f_h, 1e-3);
    let ideal = with.replace(
        "w_c_rad_s = 314.159\n",
        "w_c_rad_s = 314.159\ninner_voltage_loop = true\n",
    );
    let c = Config::from_toml_str(&ideal).unwrap();
    let f = c.network_filter(1).unwrap();
    assert_eq!(
        (f.l_f_h, f.r_f_ohm, f.c_f_f, f.r_d_ohm),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert_eq!(
        c.filter(1).unwrap().l_f_h,
        1e-3,
        "the filter values stay in the configuration"
    );
}

#[test]
fn dg_model_by_grid_per_dg_and_by_its_older_name() {
    use design::DgModel;
    let c = Config::from_toml_str(&good()).unwrap();
    assert_eq!(c.dg_model(0), DgModel::DEFAULT);
    // A double loop needs the filter it regulates; its gains are designed from it.
    let filter = "l_f_h = 1.5e-3\nr_f_ohm = 0.4\nc_f_f = 20e-6\nr_d_ohm = 3.3\n";
    let e = err(&NO_FILTER.replace(
        "w_c_rad_s = 314.159\n",
        "w_c_rad_s = 314.159\ndg_model = \"double-loop\"\n",
    ));
    assert!(e.starts_with("dg[0].l_f_h: missing"), "{e}");
    let grid = NO_FILTER.replace(
        "w_c_rad_s = 314.159\n",
        &format!("w_c_rad_s = 314.159\ndg_model = \"double-loop\"\n{filter}"),
    );
    let c = Config::from_toml_str(&grid).unwrap();
    let g = c.inner_gains(0).unwrap();
    assert!(g.kp_i_v_per_a > 0.0 && g.kr_v_a_per_vs > 0.0, "{g:?}");
    // Gains given outright are checked: an unstable current loop is named.
    let unstable = grid.replacen(
        "[[dg]]",
        "[grid.inner]\nkp_v_a_per_v = 0.045\nkr_v_a_per_vs = 9.0\nkp_i_v_per_a = 40.0\n\n[[dg]]",
        1,
    );
    let e = err(&unstable);
    assert!(
        e.starts_with("grid.inner: dg[0] (")
            && e.contains("kp_i_v_per_a = 40")
            && e.contains("unstable"),
        "{e}"
    );
    assert!(!e.contains('\n'));
    let partial = grid.replacen("[[dg]]", "[grid.inner]\nkp_i_v_per_a = 7.0\n\n[[dg]]", 1);
    assert!(err(&partial).starts_with("grid.inner: give all three"));
    assert_eq!(c.dg_model(0), DgModel::DoubleLoop);
    assert_eq!(c.dg_model(1), DgModel::DoubleLoop);
    // Per DG over the grid's choice.
    let per_dg = grid.replacen("p_max_w", "dg_model = \"ideal\"\np_max_w", 1);
    let c = Config::from_toml_str(&per_dg).unwrap();
    assert_eq!(c.dg_model(0), DgModel::Ideal);
    assert_eq!(c.dg_model(1), DgModel::DoubleLoop);
    // The older name, alone, is an alias.
    for (old, m) in [("true", DgModel::Ideal), ("false", DgModel::OpenLoop)] {
        let text = good().replace(
            "w_c_rad_s = 314.159\n",
            &format!("w_c_rad_s = 314.159\ninner_voltage_loop = {old}\n"),
        );
        assert_eq!(Config::from_toml_str(&text).unwrap().dg_model(1), m);
    }
    // Both at once: one line naming the key.
    let both = grid.replace(
        "dg_model = \"double-loop\"\n",
        "dg_model = \"double-loop\"\ninner_voltage_loop = true\n",
    );
    let e = err(&both);
    assert!(
        e.starts_with("grid.inner_voltage_loop: is the older name of grid.dg_model"),
        "{e}"
    );
    assert!(!e.contains('\n'));
    // An unknown model names the key and the choices.
    let e = err(&good().replace(
        "w_c_rad_s = 314.159\n",
        "w_c_rad_s = 314.159\ndg_model = \"double\"\n",
    ));
    assert!(e.starts_with("grid.dg_model"), "{e}");
    assert!(e.contains("double-loop") && e.contains("open-loop"), "{e}");
}

/// Found by `fuzz/run.sh` (dispatch_table, kept as a corpus input): a key holding a newline
/// was quoted verbatim, so the error message had two lines. Control characters are escaped.
#[test]
fn quoted_newlines_in_bad_input_keep_errors_on_one_line() {
    let e = design::DispatchTable::from_json("{\n\"fosm\\\\\\nf^qmes\"0\t\t\u{8}\t2")
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field") && e.contains("fosm"), "{e}");
    assert!(!e.contains('\n') && !e.contains('\u{8}'), "one line: {e:?}");

    // Found by fuzzing too: a format tag with a newline, quoted in the message.
    let table = design::Config::from_toml_str(&good())
        .unwrap()
        .table()
        .unwrap();
    let bad = table.to_json().replace(
        design::DispatchTable::FORMAT,
        "cascade-fmu dis\\npatch table v1",
    );
    let e = design::DispatchTable::from_json(&bad)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("format `cascade-fmu dis\\npatch"), "{e}");
    assert!(!e.contains('\n'), "one line: {e:?}");

    let e = err(&good().replace("[grid]\n", "[grid]\n\"v_pcc\\nv\" = 1.0\n"));
    assert!(e.starts_with("grid") && e.contains("v_pcc\\nv"), "{e}");
    assert!(
        !e.contains('\n') && !e.contains("\\nin `"),
        "one line: {e:?}"
    );
    let e = err(&good().replacen("p_max_w = 1000.0", "p_max_w = [1.0]", 1));
    assert_eq!(e, "dg[0].p_max_w: invalid type: sequence, expected f64");
    // A syntax error after a multi-byte character: the column counts characters.
    let e = err("# é\n[grid]\nv = \"é\" x");
    assert!(e.contains("line 3, column 9"), "{e}");
}
