//! The co-simulation master: Gauss–Seidel and Jacobi against hand-computed 2-step results,
//! Integer/Boolean connections, input functions, recording, CSV and configuration errors.

mod common;

use common::{dahlquist_fmu, TestFmu};
use importer::master::{Algorithm, MasterError, System, Value};
use importer::Fmu;

const H: f64 = 0.1;

/// Explicit Euler step of the test FMU with h = H.
fn euler(x: f64, k: f64, u: f64) -> f64 {
    common::euler_step(x, k, u, H)
}

/// The parameters of instances a (k = 1, x0 = 1), b (k = 2, x0 = 0.5), c (k = 0.5, x0 = -1).
fn set_parameters(sys: &mut System) {
    for (p, v) in [
        ("a.k", 1.0),
        ("a.x0", 1.0),
        ("b.k", 2.0),
        ("b.x0", 0.5),
        ("c.k", 0.5),
        ("c.x0", -1.0),
    ] {
        sys.set_start(p, v).unwrap();
    }
}

/// Three instances in a loop: a.x → b.u, b.y → c.u, c.y → a.u (y = x + u), where a and b are
/// instances of one Fmu and c of a second Fmu opened from the same archive.
/// Parameters: a (k = 1, x0 = 1), b (k = 2, x0 = 0.5), c (k = 0.5, x0 = -1).
fn ring(t: &TestFmu, algorithm: Algorithm) -> System {
    let f1 = Fmu::open(&t.path).unwrap();
    let f2 = Fmu::open(&t.path).unwrap();
    let mut sys = System::new().with_algorithm(algorithm);
    sys.add("a", f1.instantiate("a", false, false).unwrap())
        .unwrap();
    sys.add("b", f1.instantiate("b", false, false).unwrap())
        .unwrap();
    sys.add("c", f2.instantiate("c", false, false).unwrap())
        .unwrap();
    set_parameters(&mut sys);
    sys.connect("a.x", "b.u").unwrap();
    sys.connect("b.y", "c.u").unwrap();
    sys.connect("c.y", "a.u").unwrap();
    for p in ["a.x", "b.x", "c.x", "a.u", "b.u", "c.u"] {
        sys.record(p).unwrap();
    }
    sys
}

fn column(sys: &System, name: &str) -> Vec<f64> {
    sys.trace().column(name).unwrap()
}

#[test]
fn gauss_seidel_two_steps_by_hand() {
    let t = dahlquist_fmu();
    let mut sys = ring(&t, Algorithm::GaussSeidel);
    sys.initialize(0.0, 1.0).unwrap();
    sys.step(H).unwrap();
    sys.step(H).unwrap();
    assert_eq!(sys.time(), H + H);
    assert_eq!(sys.steps(), 2);

    // Initialisation (in order a, b, c; each reads the values present at that moment):
    //   a.u = c.y = c.x0 + c.u(start 0) = -1;  b.u = a.x = 1;  c.u = b.y = 0.5 + 1 = 1.5.
    // Step 1 (t = 0): a sees c at t = 0, b sees a at t = h, c sees b at t = h.
    let a_u1 = -1.0 + 1.5; // c.y = c.x(0) + c.u(0)
    let a_x1 = euler(1.0, 1.0, a_u1);
    let b_u1 = a_x1;
    let b_x1 = euler(0.5, 2.0, b_u1);
    let c_u1 = b_x1 + b_u1; // b.y at t = h
    let c_x1 = euler(-1.0, 0.5, c_u1);
    // Step 2 (t = h).
    let a_u2 = c_x1 + c_u1;
    let a_x2 = euler(a_x1, 1.0, a_u2);
    let b_u2 = a_x2;
    let b_x2 = euler(b_x1, 2.0, b_u2);
    let c_u2 = b_x2 + b_u2;
    let c_x2 = euler(c_x1, 0.5, c_u2);

    // The same numbers worked out by hand.
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(a_x1, 0.95) && close(b_x1, 0.495) && close(c_x1, -0.8055));
    assert!(close(a_x2, 0.91895) && close(b_x2, 0.487895) && close(c_x2, -0.6245405));

    assert_eq!(column(&sys, "t"), vec![0.0, H, H + H]);
    assert_eq!(column(&sys, "a.x"), vec![1.0, a_x1, a_x2]);
    assert_eq!(column(&sys, "b.x"), vec![0.5, b_x1, b_x2]);
    assert_eq!(column(&sys, "c.x"), vec![-1.0, c_x1, c_x2]);
    // Inputs as the FMUs hold them after each step.
    assert_eq!(column(&sys, "a.u"), vec![-1.0, a_u1, a_u2]);
    assert_eq!(column(&sys, "b.u"), vec![1.0, b_u1, b_u2]);
    assert_eq!(column(&sys, "c.u"), vec![1.5, c_u1, c_u2]);
    sys.terminate().unwrap();
}

#[test]
fn jacobi_two_steps_by_hand() {
    let t = dahlquist_fmu();
    let mut sys = ring(&t, Algorithm::Jacobi);
    sys.initialize(0.0, 1.0).unwrap();
    sys.step(H).unwrap();
    sys.step(H).unwrap();

    // Initialisation: all sources read first: c.y = -1 + 0, a.x = 1, b.y = 0.5 + 0.
    let (a_u0, b_u0, c_u0) = (-1.0, 1.0, 0.5);
    // Step 1: every instance sees the others at t = 0.
    let a_u1 = -1.0 + c_u0; // c.y(0)
    let b_u1 = 1.0; // a.x(0)
    let c_u1 = 0.5 + b_u0; // b.y(0)
    let a_x1 = euler(1.0, 1.0, a_u1);
    let b_x1 = euler(0.5, 2.0, b_u1);
    let c_x1 = euler(-1.0, 0.5, c_u1);
    // Step 2: everything at t = h.
    let a_u2 = c_x1 + c_u1;
    let b_u2 = a_x1;
    let c_u2 = b_x1 + b_u1;
    let a_x2 = euler(a_x1, 1.0, a_u2);
    let b_x2 = euler(b_x1, 2.0, b_u2);
    let c_x2 = euler(c_x1, 0.5, c_u2);

    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(a_x1, 0.85) && close(b_x1, 0.5) && close(c_x1, -0.8));
    assert!(close(a_x2, 0.835) && close(b_x2, 0.485) && close(c_x2, -0.61));

    assert_eq!(column(&sys, "a.x"), vec![1.0, a_x1, a_x2]);
    assert_eq!(column(&sys, "b.x"), vec![0.5, b_x1, b_x2]);
    assert_eq!(column(&sys, "c.x"), vec![-1.0, c_x1, c_x2]);
    assert_eq!(column(&sys, "a.u"), vec![a_u0, a_u1, a_u2]);
    assert_eq!(column(&sys, "b.u"), vec![b_u0, b_u1, b_u2]);
    assert_eq!(column(&sys, "c.u"), vec![c_u0, c_u1, c_u2]);
}

/// a.steps → b.offset (Integer), a.positive → b.frozen (Boolean). b.steps = b's step count +
/// its offset input, so its value tells which of a's outputs b saw.
fn discrete(t: &TestFmu, algorithm: Algorithm) -> Vec<f64> {
    let fmu = Fmu::open(&t.path).unwrap();
    let mut sys = System::new().with_algorithm(algorithm);
    sys.add("a", fmu.instantiate("a", false, false).unwrap())
        .unwrap();
    sys.add("b", fmu.instantiate("b", false, false).unwrap())
        .unwrap();
    sys.set_start("b.x0", 0.5).unwrap();
    sys.connect("a.steps", "b.offset").unwrap();
    sys.connect("a.positive", "b.frozen").unwrap();
    sys.record("b.steps").unwrap();
    sys.record("b.frozen").unwrap();
    sys.record("b.x").unwrap();
    sys.simulate(0.0, 2.0 * H, H).unwrap();
    assert_eq!(sys.get("b.frozen").unwrap(), Value::Boolean(true));
    assert_eq!(column(&sys, "b.frozen"), vec![1.0, 1.0, 1.0]);
    assert_eq!(column(&sys, "b.x"), vec![0.5, 0.5, 0.5], "b is frozen");
    column(&sys, "b.steps")
}

#[test]
fn integer_and_boolean_connections_pin_the_order() {
    let t = dahlquist_fmu();
    // Gauss–Seidel: b sees a.steps after a's step: 1 + 1, then 2 + 2.
    assert_eq!(discrete(&t, Algorithm::GaussSeidel), vec![0.0, 2.0, 4.0]);
    // Jacobi: b sees a.steps before a's step: 1 + 0, then 2 + 1.
    assert_eq!(discrete(&t, Algorithm::Jacobi), vec![0.0, 1.0, 3.0]);
}

#[test]
fn input_functions_are_held_over_each_step() {
    let t = dahlquist_fmu();
    let fmu = Fmu::open(&t.path).unwrap();
    let mut sys = System::new();
    sys.add("p", fmu.instantiate("p", false, false).unwrap())
        .unwrap();
    sys.set_start("p.k", 2.0).unwrap();
    sys.set_input_fn("p.u", |t| 1.0 + 10.0 * t).unwrap();
    sys.set_input_value_fn("p.offset", |t| Value::Integer(if t > 0.05 { 5 } else { 0 }))
        .unwrap();
    sys.set_start("p.label", "from the master").unwrap();
    sys.record("p.x").unwrap();
    sys.record("p.u").unwrap();
    sys.record("p.steps").unwrap();
    sys.initialize(0.0, 3.0 * H).unwrap();
    sys.run_until(3.0 * H, H).unwrap();
    let x1 = euler(1.0, 2.0, 1.0 + 10.0 * 0.0);
    let x2 = euler(x1, 2.0, 1.0 + 10.0 * H);
    let x3 = euler(x2, 2.0, 1.0 + 10.0 * (H + H));
    assert_eq!(column(&sys, "p.x"), vec![1.0, x1, x2, x3]);
    assert_eq!(
        column(&sys, "p.u"),
        vec![1.0, 1.0, 1.0 + 10.0 * H, 1.0 + 10.0 * (H + H)]
    );
    assert_eq!(column(&sys, "p.steps"), vec![0.0, 1.0, 7.0, 8.0]);
    assert_eq!(sys.get_real("p.x").unwrap(), x3);
    assert_eq!(
        sys.get("p.label").unwrap(),
        Value::String("from the master".into())
    );
}

/// An instance feeding its own input through its direct feedthrough (y = x + u → u) sees its
/// output at t: u takes y = x + u of the step's start, next to an input function on another
/// input. Both algorithms agree.
#[test]
fn an_instance_feeding_itself_reads_its_own_output_at_t() {
    let t = dahlquist_fmu();
    for algorithm in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        let fmu = Fmu::open(&t.path).unwrap();
        let mut sys = System::new().with_algorithm(algorithm);
        sys.add("a", fmu.instantiate("a", false, false).unwrap())
            .unwrap();
        sys.connect("a.y", "a.u").unwrap();
        sys.set_input_value_fn("a.offset", |t| Value::Integer(if t > 0.05 { 3 } else { 0 }))
            .unwrap();
        sys.record("a.x").unwrap();
        sys.record("a.u").unwrap();
        sys.record("a.steps").unwrap();
        sys.simulate(0.0, 2.0 * H, H).unwrap();
        // Initialisation: u = y = x0 + 0 = 1.
        let u1 = 1.0 + 1.0;
        let x1 = euler(1.0, 1.0, u1);
        let u2 = x1 + u1;
        let x2 = euler(x1, 1.0, u2);
        assert_eq!(column(&sys, "a.u"), vec![1.0, u1, u2], "{algorithm:?}");
        assert_eq!(column(&sys, "a.x"), vec![1.0, x1, x2], "{algorithm:?}");
        assert_eq!(
            column(&sys, "a.steps"),
            vec![0.0, 1.0, 5.0],
            "{algorithm:?}"
        );
    }
}

#[test]
fn recorder_writes_csv_and_honours_record_every() {
    let t = dahlquist_fmu();
    let fmu = Fmu::open(&t.path).unwrap();
    let mut sys = System::new();
    sys.add("q", fmu.instantiate("q", false, false).unwrap())
        .unwrap();
    sys.record_all_outputs().unwrap();
    sys.set_record_every(2);
    sys.simulate(0.0, 0.5, 0.125).unwrap();
    let rec = sys.trace();
    assert_eq!(
        rec.names(),
        &["t", "q.x", "q.y", "q.steps", "q.resource_ok", "q.positive"]
    );
    assert_eq!(rec.column("t").unwrap(), [0.0, 0.25, 0.5]);
    let csv = rec.to_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q.x,q.y,q.steps,q.resource_ok,q.positive"
    );
    assert_eq!(lines.next().unwrap(), "0,1,1,0,1,1");
    let mut x = 1.0;
    for _ in 0..2 {
        x = common::euler_step(x, 1.0, 0.0, 0.125);
    }
    let row2: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(row2, vec![0.25, x, x, 2.0, 1.0, 1.0]);
    assert_eq!(csv.lines().count(), 4);

    let out = t.dir.path().join("results.csv");
    sys.write_csv(&out).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), csv);
}

#[test]
fn configuration_errors_are_clear() {
    let t = dahlquist_fmu();
    let fmu = Fmu::open(&t.path).unwrap();
    let mut sys = System::new();
    sys.add("a", fmu.instantiate("a", false, false).unwrap())
        .unwrap();
    sys.add("b", fmu.instantiate("b", false, false).unwrap())
        .unwrap();
    let e = sys
        .add("a", fmu.instantiate("a2", false, false).unwrap())
        .unwrap_err();
    assert!(matches!(e, MasterError::DuplicateInstance(_)), "{e}");
    let e = sys
        .add("x.y", fmu.instantiate("a3", false, false).unwrap())
        .unwrap_err();
    assert!(matches!(e, MasterError::InvalidInstanceName(_)), "{e}");

    let e = sys.connect("a.x", "b.offset").unwrap_err();
    assert!(
        e.to_string().contains("is Integer but \"a.x\" is Real"),
        "{e}"
    );
    let e = sys.connect("a.u", "b.u").unwrap_err();
    assert!(e.to_string().contains("only outputs"), "{e}");
    let e = sys.connect("a.x", "b.y").unwrap_err();
    assert!(e.to_string().contains("not Input"), "{e}");
    let e = sys.connect("a.nope", "b.u").unwrap_err();
    assert!(matches!(e, MasterError::UnknownVariable { .. }), "{e}");
    assert!(e.to_string().contains("nope"), "{e}");
    let e = sys.connect("zz.x", "b.u").unwrap_err();
    assert!(matches!(e, MasterError::UnknownInstance { .. }), "{e}");
    sys.connect("a.x", "b.u").unwrap();
    let e = sys.connect("a.y", "b.u").unwrap_err();
    assert!(matches!(e, MasterError::AlreadyDriven { .. }), "{e}");
    let e = sys.set_input_fn("b.u", |_| 0.0).unwrap_err();
    assert!(matches!(e, MasterError::AlreadyDriven { .. }), "{e}");
    let e = sys.set_input_fn("a.offset", |_| 0.0).unwrap_err();
    assert!(e.to_string().contains("set_input_value_fn"), "{e}");
    let e = sys.set_start("a.k", 1).unwrap_err();
    assert!(e.to_string().contains("is Real"), "{e}");
    let e = sys.record("a.label").unwrap_err();
    assert!(e.to_string().contains("String"), "{e}");

    let e = sys.step(H).unwrap_err();
    assert!(matches!(e, MasterError::Phase(_)), "{e}");
    sys.initialize(0.0, 1.0).unwrap();
    let e = sys.connect("a.y", "a.u").unwrap_err();
    assert!(matches!(e, MasterError::Phase(_)), "{e}");
    let e = sys.step(-1.0).unwrap_err();
    assert!(matches!(e, MasterError::Phase(_)), "{e}");
}

#[test]
fn a_failing_fmu_call_stops_the_system_with_the_fmus_reason() {
    let t = dahlquist_fmu();
    let fmu = Fmu::open(&t.path).unwrap();
    let mut sys = System::new();
    sys.add("a", fmu.instantiate("a", false, false).unwrap())
        .unwrap();
    // A fixed parameter cannot be changed after initialisation: an input function on it is
    // refused at configuration (it is not an input) ...
    assert!(sys.set_input_fn("a.k", |_| 2.0).is_err());
    // ... and a start value for an output is refused by the FMU at initialisation.
    sys.set_start("a.x", 3.0).unwrap();
    let e = sys.initialize(0.0, 1.0).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("fmi2SetReal returned fmi2Error"), "{msg}");
    assert!(msg.contains("variable cannot be set"), "{msg}");
    assert!(msg.contains("instance \"a\""), "{msg}");
    assert!(matches!(sys.step(H).unwrap_err(), MasterError::Phase(_)));
    sys.terminate().unwrap();
}

#[test]
fn system_runs_in_another_thread() {
    let t = dahlquist_fmu();
    let sys = ring(&t, Algorithm::GaussSeidel);
    let handle = std::thread::spawn(move || {
        let mut sys = sys;
        sys.simulate(0.0, 1.0, H).unwrap();
        sys.trace().len()
    });
    assert_eq!(handle.join().unwrap(), 11);
}

/// One source read by two instances, once before and once after it is set and stepped:
/// order b, a, c with a.y → b.u, a.x → c.u, c.y → a.u (a has direct feedthrough, y = x + u).
/// The master reads a's Real outputs (y and x) together and reuses them only while a is
/// unchanged: c must see a.x after a's step (Gauss–Seidel), b and c both a at t (Jacobi).
#[test]
fn a_source_read_for_several_instances_is_read_anew_after_it_changes() {
    let t = dahlquist_fmu();
    for algorithm in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        let fmu = Fmu::open(&t.path).unwrap();
        let mut sys = System::new().with_algorithm(algorithm);
        for name in ["b", "a", "c"] {
            sys.add(name, fmu.instantiate(name, false, false).unwrap())
                .unwrap();
        }
        set_parameters(&mut sys);
        sys.connect("a.y", "b.u").unwrap();
        sys.connect("a.x", "c.u").unwrap();
        sys.connect("c.y", "a.u").unwrap();
        for p in ["a.u", "b.u", "c.u", "c.x"] {
            sys.record(p).unwrap();
        }
        sys.simulate(0.0, 2.0 * H, H).unwrap();
        let gs = algorithm == Algorithm::GaussSeidel;
        // Initialisation, in order b, a, c (Jacobi: everything read before anything is set).
        let a_u0 = -1.0; // c.y = c.x0 + c.u(start 0)
        let b_u0 = 1.0; // a.y = a.x0 + a.u (its start value 0: a is set after b)
        let c_u0 = 1.0; // a.x0
                        // Step 1 from t = 0.
        let b_u1 = 1.0 + a_u0; // a.y(0) = a.x0 + a.u0
        let a_u1 = -1.0 + c_u0; // c.y(0)
        let a_x1 = euler(1.0, 1.0, a_u1);
        let c_u1 = if gs { a_x1 } else { 1.0 }; // a.x after a's step, or at t
        let c_x1 = euler(-1.0, 0.5, c_u1);
        // Step 2 from t = h.
        let b_u2 = a_x1 + a_u1; // a.y(h)
        let a_u2 = c_x1 + c_u1; // c.y(h)
        let a_x2 = euler(a_x1, 1.0, a_u2);
        let c_u2 = if gs { a_x2 } else { a_x1 };
        let c_x2 = euler(c_x1, 0.5, c_u2);
        assert_eq!(column(&sys, "b.u"), vec![b_u0, b_u1, b_u2], "{algorithm:?}");
        assert_eq!(column(&sys, "a.u"), vec![a_u0, a_u1, a_u2], "{algorithm:?}");
        assert_eq!(column(&sys, "c.u"), vec![c_u0, c_u1, c_u2], "{algorithm:?}");
        assert_eq!(column(&sys, "c.x"), vec![-1.0, c_x1, c_x2], "{algorithm:?}");
    }
}

/// A call that fails in a step of plain batches (every transfer Real, the master's plain
/// Gauss–Seidel loop with its inline FMI 2.0 calls): the step fails, naming the instance, the
/// call and the FMU's reason from its log, and the system takes no more steps; an instance
/// that returned fmi2Fatal is not called again (the refusal says so).
#[test]
fn a_call_failing_in_a_plain_step_names_the_instance_the_call_and_the_reason() {
    let t = dahlquist_fmu();
    let mut sys = ring(&t, Algorithm::GaussSeidel);
    sys.initialize(0.0, 1.0).unwrap();
    sys.step(H).unwrap();
    // b terminated behind the master's back: its fmi2SetReal of u is refused.
    sys.instance("b").unwrap().terminate().unwrap();
    let msg = sys.step(H).unwrap_err().to_string();
    for part in [
        "setting inputs of instance \"b\"",
        "fmi2SetReal returned fmi2Error",
        "input set in a wrong state",
    ] {
        assert!(msg.contains(part), "{part:?} not in {msg}");
    }
    assert!(matches!(sys.step(H).unwrap_err(), MasterError::Phase(_)));
    assert_eq!(sys.steps(), 1);

    let mut sys = ring(&t, Algorithm::GaussSeidel);
    sys.initialize(0.0, 1.0).unwrap();
    // c made Fatal (an infinite step): the master's next call to it (a reads c.y first) is
    // refused unmade.
    let c = sys.instance("c").unwrap();
    assert!(c.do_step(0.0, f64::INFINITY, true).is_err());
    assert!(c.is_fatal());
    let msg = sys.step(H).unwrap_err().to_string();
    for part in [
        "reading connected outputs of instance \"c\"",
        "fmi2GetReal was not called",
        "fmi2Fatal earlier",
    ] {
        assert!(msg.contains(part), "{part:?} not in {msg}");
    }
}

/// The flat Gauss–Seidel step of an all-Real plan (`master::flat`) against the general loop,
/// which an Integer connection that changes no Real (a.steps → b.offset: `offset` moves only
/// `steps`) forces on the same system: for 400 wirings of 2 to 5 instances (each `u` from an
/// input function or from `x` or `y` of any instance, itself included, in any order), the
/// same Real trace bit for bit over five steps. The flat step works out once which outputs
/// it must read again; the general loop tests at each read.
#[test]
fn the_flat_step_of_real_connections_is_the_general_loop() {
    let t = dahlquist_fmu();
    let fmu = Fmu::open(&t.path).unwrap();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = |m: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % m
    };
    let names = ["a", "b", "c", "d", "e"];
    for case in 0..400 {
        let n = 2 + next(4) as usize;
        // Per instance: its k, its x0 and where its u comes from (0: a function; else
        // instance (s - 1) / 2's x or y).
        let wiring: Vec<(f64, f64, u64)> = (0..n)
            .map(|_| {
                (
                    0.5 + next(8) as f64 * 0.25,
                    next(9) as f64 - 4.0,
                    next(2 * n as u64 + 1),
                )
            })
            .collect();
        let run = |general: bool| {
            let mut sys = System::new();
            for name in &names[..n] {
                sys.add(name, fmu.instantiate(name, false, false).unwrap())
                    .unwrap();
            }
            for (i, &(k, x0, src)) in wiring.iter().enumerate() {
                sys.set_start(&format!("{}.k", names[i]), k).unwrap();
                sys.set_start(&format!("{}.x0", names[i]), x0).unwrap();
                let u = format!("{}.u", names[i]);
                if src == 0 {
                    let phase = i as f64;
                    sys.set_input_fn(&u, move |t| (10.0 * t + phase).sin())
                        .unwrap();
                } else {
                    let j = (src as usize - 1) / 2;
                    let out = if src % 2 == 1 { "x" } else { "y" };
                    sys.connect(&format!("{}.{out}", names[j]), &u).unwrap();
                }
                sys.record(&format!("{}.x", names[i])).unwrap();
                sys.record(&u).unwrap();
            }
            if general {
                sys.connect("a.steps", "b.offset").unwrap();
            }
            sys.simulate(0.0, 5.0 * H, H).unwrap();
            names[..n]
                .iter()
                .flat_map(|name| [format!("{name}.x"), format!("{name}.u")])
                .map(|c| {
                    column(&sys, &c)
                        .into_iter()
                        .map(f64::to_bits)
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(false), run(true), "case {case}: {wiring:?}");
    }
}
